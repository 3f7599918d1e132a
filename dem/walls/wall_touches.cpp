// WallSet::touches: the contacts of one particle with its candidate wall elements.
//
// Mesh seams. Every touching triangle reports its closest point, classified as face, edge or
// vertex. A point on an edge or vertex is a real contact only when every other touching
// triangle that contains that edge or vertex has its closest point there too; otherwise the
// particle is closer to the face of a neighbour (flat seam, convex side of a fold) and the
// edge or vertex is skipped. Contacts of one wall with the same contact point (two triangles
// meeting at a seam under the particle, a vertex shared by a fan) count once. So a sphere
// rolling over a flat seam always sees exactly one contact, with the plane's overlap.
//
// History across elements: when the surviving contact moves from triangle A to triangle B
// (B's entry has no history yet), B takes over A's history if A shares a vertex with B and A
// is no longer a surviving contact; the tangential spring of eq. (5) therefore continues over
// the seam instead of restarting at zero. Every candidate that is not a surviving contact has
// its history cleared (the contact ended).
#include <algorithm>
#include <cmath>
#include <cassert>

#include "dem/walls/wall_geometry.hpp"
#include "dem/walls/wall_set_impl.hpp"

namespace burden::dem {

namespace {

// Two contact points of one wall closer than this fraction of the radius are one contact.
constexpr double kSameContactRelTol = 1e-9;

struct MeshItem {
  std::size_t slot;  // position in the particle's run of candidates on this wall
  TriangleFeature feature;
  int index;
  Vec3 point, normal;
  double overlap;
  bool keep;
};

bool contains(const std::array<int, 3>& t, int v) { return t[0] == v || t[1] == v || t[2] == v; }

int shared_vertices(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  return int(contains(b, a[0])) + int(contains(b, a[1])) + int(contains(b, a[2]));
}

int feature_rank(TriangleFeature f) {
  return f == TriangleFeature::Face ? 0 : f == TriangleFeature::Edge ? 1 : 2;
}

SurfacePoint primitive_point(const WallData& w, const Vec3& x) {
  switch (w.kind) {
    case WallKind::Plane: return closest_on_plane(w.plane_world, x);
    case WallKind::Cylinder: return closest_on_cylinder(w.cylinder_world, x);
    default: return closest_on_cone(w.cone_world, x);
  }
}

struct Scratch {
  std::vector<MeshItem> items;
  std::vector<std::size_t> order;
  std::vector<char> survivor;
};

// Resolves the contacts of a particle (centre x, radius r) with one mesh wall, given its
// candidates [run, run + n); calls emit(normal, overlap, point, history) per contact.
template <class Emit>
void mesh_contacts(const WallData& w, WallCandidate* run, std::size_t n, const Vec3& x, double r,
                   Scratch& s, Emit&& emit) {
  const TriangleMesh& m = w.world_mesh;
  const double tol = kSameContactRelTol * r;
  s.items.clear();
  for (std::size_t k = 0; k < n; ++k) {
    const auto& t = m.triangles[run[k].element];
    const Vec3& a = m.vertices[t[0]];
    const Vec3& face_normal = m.normals[run[k].element];
    // No point of the triangle is nearer than its plane: most candidates (within the skin,
    // not touching) are rejected here without the closest-point computation.
    if (std::abs(face_normal.dot(x - a)) >= r) continue;
    const TrianglePoint tp = closest_point_on_triangle(x, a, m.vertices[t[1]], m.vertices[t[2]]);
    double dist;
    Vec3 normal;
    if (tp.feature == TriangleFeature::Face) {
      const double signed_dist = face_normal.dot(x - a);
      dist = std::abs(signed_dist);
      normal = signed_dist >= 0.0 ? face_normal : Vec3(-face_normal);
    } else {
      const Vec3 d = x - tp.point;
      dist = d.norm();
      normal = dist > 0.0 ? Vec3(d / dist) : face_normal;
    }
    if (dist < r) s.items.push_back({k, tp.feature, tp.index, tp.point, normal, r - dist, true});
  }
  if (s.items.empty()) {  // no triangle touches (the usual case): every contact has ended
    for (std::size_t k = 0; k < n; ++k)
      if (!all_bits_zero(run[k].history)) run[k].history.setZero();
    return;
  }

  // Edges and vertices that are not a closest point of every triangle around them.
  for (MeshItem& e : s.items) {
    if (e.feature == TriangleFeature::Face) continue;
    const auto& t = m.triangles[run[e.slot].element];
    const int v0 = t[e.index];
    const int v1 = e.feature == TriangleFeature::Edge ? t[(e.index + 1) % 3] : v0;
    for (const MeshItem& o : s.items) {
      if (&o == &e) continue;
      const auto& u = m.triangles[run[o.slot].element];
      if (contains(u, v0) && contains(u, v1) && (o.point - e.point).norm() > tol) {
        e.keep = false;
        break;
      }
    }
  }

  // Coincident contact points count once: keep the one that carries history, else the face.
  s.order.resize(s.items.size());
  for (std::size_t k = 0; k < s.items.size(); ++k) s.order[k] = k;
  std::sort(s.order.begin(), s.order.end(), [&](std::size_t a, std::size_t b) {
    const MeshItem &ia = s.items[a], &ib = s.items[b];
    const bool ha = run[ia.slot].history.squaredNorm() > 0.0;
    const bool hb = run[ib.slot].history.squaredNorm() > 0.0;
    if (ha != hb) return ha;
    if (ia.feature != ib.feature) return feature_rank(ia.feature) < feature_rank(ib.feature);
    return run[ia.slot].element < run[ib.slot].element;
  });
  for (std::size_t a = 0; a < s.order.size(); ++a) {
    MeshItem& ia = s.items[s.order[a]];
    if (!ia.keep) continue;
    for (std::size_t b = 0; b < a; ++b) {
      const MeshItem& ib = s.items[s.order[b]];
      if (ib.keep && (ib.point - ia.point).norm() <= tol) {
        ia.keep = false;
        break;
      }
    }
  }

  s.survivor.assign(n, 0);
  for (const MeshItem& it : s.items)
    if (it.keep) s.survivor[it.slot] = 1;

  // A new contact continues the history of an adjacent element it replaces.
  for (const MeshItem& it : s.items) {
    if (!it.keep || run[it.slot].history.squaredNorm() > 0.0) continue;
    const auto& t = m.triangles[run[it.slot].element];
    std::size_t donor = n;
    int best_shared = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (s.survivor[k] || run[k].history.squaredNorm() == 0.0) continue;
      const int shared = shared_vertices(t, m.triangles[run[k].element]);
      if (shared > best_shared) {
        best_shared = shared;
        donor = k;
      }
    }
    if (donor < n) {
      run[it.slot].history = run[donor].history;
      run[donor].history.setZero();
    }
  }
  for (std::size_t k = 0; k < n; ++k)
    if (!s.survivor[k]) run[k].history.setZero();
  for (const MeshItem& it : s.items)
    if (it.keep) emit(it.normal, it.overlap, it.point, &run[it.slot].history);
}

}  // namespace

int WallSet::touches(Index i, const ParticleStore& p, WallTouch* out, int max_out) {
  if (!impl_) return 0;  // no walls (called per particle per step: no out-of-line impl())
  Impl& s = *impl_;
  if (!s.built || std::size_t(i) + 1 >= s.offsets.size()) return 0;
  assert(s.row_id[i] == p.id[i] && "wall candidates are stale: rebuild after a re-sort");
  const Vec3& x = p.x[i];
  const double r = p.radius[i];
  int count = 0;

  const Index end = s.offsets[i + 1];
  for (Index k = s.offsets[i]; k < end;) {
    const std::uint32_t wall = s.candidates[k].wall;
    const WallData& w = s.walls[wall];
    auto emit = [&](const Vec3& normal, double overlap, const Vec3& point, Vec3* history) {
      if (count >= max_out) return;  // the caller's buffer is full; further contacts dropped
      out[count++] = {normal, overlap, point, w.pose.velocity_at(point), history, w.material,
                      static_cast<int>(wall)};
    };
    if (w.kind != WallKind::Mesh) {
      const SurfacePoint sp = primitive_point(w, x);
      Vec3& history = s.candidates[k].history;
      if (sp.gap > -r && sp.gap < r)
        emit(sp.normal, r - sp.gap, sp.point, &history);
      else if (!all_bits_zero(history))  // most candidates are apart and already zero
        history.setZero();
      ++k;
      continue;
    }
    Index run_end = k;
    while (run_end < end && s.candidates[run_end].wall == wall) ++run_end;
    thread_local Scratch scratch;  // here: a thread_local is checked on every use
    mesh_contacts(w, &s.candidates[k], run_end - k, x, r, scratch, emit);
    k = run_end;
  }
  return count;
}

}  // namespace burden::dem
