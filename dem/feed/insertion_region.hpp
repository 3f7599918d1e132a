#pragma once
// Where the feeder places particles: a cylinder whose cross-section is the feeder pipe's
// (a disk of centre, radius and unit normal) and whose extent is a range of heights along the
// normal. Placement is random, and a candidate is kept only when it overlaps neither a particle
// already near the region nor one placed earlier in the same batch; the check uses a local
// hash grid over those particles only, never all pairs of the whole store.
#include <unordered_map>
#include <vector>

#include "dem/core/types.hpp"
#include "dem/feed/feed_random.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

struct InsertionRegion {
  Vec3 centre_m = Vec3::Zero();
  double radius_m = 0.0;
  Vec3 normal = Vec3(0, 0, -1);  // unit; the feeder axis, pointing the way the particles go
  double height_min_m = 0.0;     // range of centre offsets along the normal from centre_m
  double height_max_m = 0.0;
};

/// Whether a particle at x of radius r could touch a new one of radius up to max_new_radius_m
/// inside the region: the particles a batch must know about.
bool may_touch_region(const InsertionRegion& region, const Vec3& x, double r,
                      double max_new_radius_m);

/// One batch's view of the region: the particles that could touch a new one, plus those placed
/// during the batch. Build it at the start of a batch, discard it at the end.
class RegionOccupancy {
 public:
  /// Gathers the particles of `p` whose sphere can reach a new particle of radius up to
  /// max_new_radius_m inside the region (one O(N) scan; the grid is local to the region).
  RegionOccupancy(const InsertionRegion& region, const ParticleStore& p, double max_new_radius_m);

  /// Tries up to max_attempts random centres for a sphere of radius r (fully inside the
  /// cylinder) that overlaps nothing known; on success records it and returns true.
  bool place(double radius_m, int max_attempts, FeedRng& rng, Vec3& centre_out);

  std::size_t known() const { return centres_.size(); }

 private:
  using CellKey = std::int64_t;
  CellKey key_of(const Vec3& local) const;
  void insert(const Vec3& local, double radius_m);
  bool overlaps(const Vec3& local, double radius_m) const;
  Vec3 to_local(const Vec3& x) const;

  InsertionRegion region_;
  Vec3 e1_, e2_;             // completes the normal to a right-handed frame
  Vec3 lower_;               // local corner of the gridded box
  double cell_m_ = 0.0;      // >= 2 x largest radius: a touching pair lies in adjacent cells
  std::int64_t n_cells_[3] = {1, 1, 1};
  std::vector<Vec3> centres_;  // local coordinates
  std::vector<double> radii_;
  std::unordered_map<CellKey, std::vector<std::uint32_t>> cells_;
};

}  // namespace burden::dem
