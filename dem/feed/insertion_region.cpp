#include "dem/feed/insertion_region.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace burden::dem {

bool may_touch_region(const InsertionRegion& region, const Vec3& x, double r,
                      double max_new_radius_m) {
  // In the region's frame, as RegionOccupancy takes it (the same arithmetic, the same answer).
  const Vec3& n = region.normal;
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 e1 = n.cross(helper).normalized();
  const Vec3 e2 = n.cross(e1);
  const Vec3 d = x - region.centre_m;
  const Vec3 local(d.dot(e1), d.dot(e2), d.dot(n));
  const double reach = r + max_new_radius_m;
  return local.z() >= region.height_min_m - reach && local.z() <= region.height_max_m + reach &&
         std::hypot(local.x(), local.y()) <= region.radius_m + reach;
}

RegionOccupancy::RegionOccupancy(const InsertionRegion& region, const ParticleStore& p,
                                 double max_new_radius_m)
    : region_(region) {
  assert(std::abs(region.normal.norm() - 1.0) < 1e-12);
  const Vec3& n = region_.normal;
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  e1_ = n.cross(helper).normalized();
  e2_ = n.cross(e1_);

  // Pass 1: the largest radius among the particles that can touch the region.
  std::vector<std::size_t> near;
  double r_max = max_new_radius_m;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (may_touch_region(region_, p.x[i], p.radius[i], max_new_radius_m)) {
      near.push_back(i);
      r_max = std::max(r_max, p.radius[i]);
    }
  cell_m_ = 2.0 * r_max;
  const double margin = 2.0 * r_max;  // every gathered centre lies inside the box
  lower_ = Vec3(-region_.radius_m - margin, -region_.radius_m - margin,
                region_.height_min_m - margin);
  const Vec3 upper(region_.radius_m + margin, region_.radius_m + margin,
                   region_.height_max_m + margin);
  for (int k = 0; k < 3; ++k)
    n_cells_[k] = std::max<std::int64_t>(1, std::ceil((upper[k] - lower_[k]) / cell_m_));
  for (std::size_t i : near) insert(to_local(p.x[i]), p.radius[i]);
}

Vec3 RegionOccupancy::to_local(const Vec3& x) const {
  const Vec3 d = x - region_.centre_m;
  return Vec3(d.dot(e1_), d.dot(e2_), d.dot(region_.normal));
}

RegionOccupancy::CellKey RegionOccupancy::key_of(const Vec3& local) const {
  std::int64_t c[3];
  for (int k = 0; k < 3; ++k)
    c[k] = std::clamp<std::int64_t>(static_cast<std::int64_t>((local[k] - lower_[k]) / cell_m_), 0,
                                    n_cells_[k] - 1);
  return (c[2] * n_cells_[1] + c[1]) * n_cells_[0] + c[0];
}

void RegionOccupancy::insert(const Vec3& local, double radius_m) {
  cells_[key_of(local)].push_back(static_cast<std::uint32_t>(centres_.size()));
  centres_.push_back(local);
  radii_.push_back(radius_m);
}

bool RegionOccupancy::overlaps(const Vec3& local, double radius_m) const {
  std::int64_t c[3];
  for (int k = 0; k < 3; ++k)
    c[k] = std::clamp<std::int64_t>(static_cast<std::int64_t>((local[k] - lower_[k]) / cell_m_), 0,
                                    n_cells_[k] - 1);
  for (std::int64_t z = std::max<std::int64_t>(0, c[2] - 1); z <= std::min(n_cells_[2] - 1, c[2] + 1); ++z)
    for (std::int64_t y = std::max<std::int64_t>(0, c[1] - 1); y <= std::min(n_cells_[1] - 1, c[1] + 1); ++y)
      for (std::int64_t x = std::max<std::int64_t>(0, c[0] - 1); x <= std::min(n_cells_[0] - 1, c[0] + 1); ++x) {
        const auto it = cells_.find((z * n_cells_[1] + y) * n_cells_[0] + x);
        if (it == cells_.end()) continue;
        for (std::uint32_t j : it->second) {
          const double touch = radius_m + radii_[j];
          if ((centres_[j] - local).squaredNorm() < touch * touch) return true;
        }
      }
  return false;
}

bool RegionOccupancy::place(double radius_m, int max_attempts, FeedRng& rng, Vec3& centre_out) {
  assert(2.0 * radius_m <= cell_m_ + 1e-15);
  const double r_room = region_.radius_m - radius_m;  // the whole sphere inside the pipe
  if (r_room < 0.0) return false;
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    // Uniform over the disk: radius ∝ sqrt(u).
    const double rho = r_room * std::sqrt(rng.uniform01());
    const double phi = 2.0 * kPi * rng.uniform01();
    const double h = rng.uniform(region_.height_min_m, region_.height_max_m);
    const Vec3 local(rho * std::cos(phi), rho * std::sin(phi), h);
    if (overlaps(local, radius_m)) continue;
    insert(local, radius_m);
    centre_out = region_.centre_m + local.x() * e1_ + local.y() * e2_ + local.z() * region_.normal;
    return true;
  }
  return false;
}

}  // namespace burden::dem
