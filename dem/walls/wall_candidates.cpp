// WallSet::build_candidates: per-particle candidate wall elements within the skin, with the
// triangles of each mesh binned on a uniform grid so the cost is not N_particles x N_triangles.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "dem/core/capacity.hpp"
#include "dem/core/work_split.hpp"
#include "dem/particles/particle_skin.hpp"
#include "dem/walls/wall_geometry.hpp"
#include "dem/walls/wall_set_impl.hpp"

namespace burden::dem {

namespace {

// The grid never holds more cells than this (8 MB of offsets) nor more than kCellsPerTriangle
// per triangle; past either the cells grow.
constexpr std::size_t kMaxGridCells = std::size_t(1) << 21;
constexpr std::size_t kCellsPerTriangle = 64;
constexpr double kCellGrowth = 1.25;       // cell size factor per try when over the limit
constexpr double kMinCell_m = 1e-9;
constexpr std::size_t kParallelMinParticles = 512;  // below this a thread team costs more

// Bins every triangle of the body-frame mesh into each cell whose centre is within reach +
// half a cell diagonal of it: a point within `reach` of the triangle then finds it in its own
// cell. The grid spans the mesh's box grown by the reach, so a point outside it has no
// triangle within reach. Built in the body frame, it holds for every pose of a moving mesh
// and is built once (again only if a larger reach is needed).
TriangleGrid build_grid(const TriangleMesh& m, double reach) {
  TriangleGrid g;
  g.reach = reach;
  Eigen::AlignedBox3d box;
  for (const Vec3& v : m.vertices) box.extend(v);
  box.min().array() -= reach;
  box.max().array() += reach;
  const std::size_t limit = std::min(kMaxGridCells, kCellsPerTriangle * m.triangles.size() + 64);
  const Vec3 extent = box.sizes();
  g.h = std::max(reach, kMinCell_m);
  auto cells = [&] {
    double total = 1.0;
    for (int k = 0; k < 3; ++k) total *= std::max(1.0, std::ceil(extent[k] / g.h));
    return total;
  };
  while (cells() > static_cast<double>(limit)) g.h *= kCellGrowth;
  for (int k = 0; k < 3; ++k)
    g.n[k] = std::max(1LL, static_cast<long long>(std::ceil(extent[k] / g.h)));
  g.lo = box.min();
  const double half_diagonal = 0.5 * std::sqrt(3.0) * g.h;
  const std::size_t n_cells = static_cast<std::size_t>(g.n[0] * g.n[1] * g.n[2]);

  auto for_cells_of = [&](std::size_t f, auto&& use) {
    const auto& t = m.triangles[f];
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    std::array<long long, 3> c0, c1;
    for (int k = 0; k < 3; ++k) {
      const double lo = std::min({a[k], b[k], c[k]}) - reach - g.lo[k];
      const double hi = std::max({a[k], b[k], c[k]}) + reach - g.lo[k];
      c0[k] = std::max(0LL, static_cast<long long>(std::floor(lo / g.h)));
      c1[k] = std::min(g.n[k] - 1, static_cast<long long>(std::floor(hi / g.h)));
    }
    for (long long z = c0[2]; z <= c1[2]; ++z)
      for (long long y = c0[1]; y <= c1[1]; ++y)
        for (long long x = c0[0]; x <= c1[0]; ++x) {
          const Vec3 centre = g.lo + g.h * Vec3(x + 0.5, y + 0.5, z + 0.5);
          if (distance_to_triangle(centre, a, b, c) <= reach + half_diagonal)
            use(static_cast<std::size_t>((z * g.n[1] + y) * g.n[0] + x));
        }
  };
  g.start.assign(n_cells + 1, 0);
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for_cells_of(f, [&](std::size_t cell) { ++g.start[cell + 1]; });
  for (std::size_t c = 0; c < n_cells; ++c) g.start[c + 1] += g.start[c];
  g.tris.resize(g.start[n_cells]);
  std::vector<Index> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for_cells_of(f, [&](std::size_t cell) { g.tris[fill[cell]++] = static_cast<std::uint32_t>(f); });
  return g;
}

SurfacePoint primitive_point(const WallData& w, const Vec3& x) {
  switch (w.kind) {
    case WallKind::Plane: return closest_on_plane(w.plane_world, x);
    case WallKind::Cylinder: return closest_on_cylinder(w.cylinder_world, x);
    default: return closest_on_cone(w.cone_world, x);
  }
}


// Calls emit(wall, element) for every candidate of the particle at x with contact range
// `range` (radius + skin + margin), walls in order; a particle outside a mesh's grid tests all
// of that mesh's triangles within reach of its bounding sphere.
template <class Impl, class Emit>
void visit_candidates(const Impl& s, const Vec3& x, double range, Emit&& emit) {
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    const WallData& wall = s.walls[w];
    if (wall.kind != WallKind::Mesh) {
      const double gap = primitive_point(wall, x).gap;
      if (gap > -range && gap < range) emit(w, 0);
      continue;
    }
    // In the body frame, where the grid is: the distances are the world ones.
    const TriangleMesh& m = wall.body_mesh;
    const Vec3 xb = wall.pose.R.transpose() * (x - wall.pose.T);
    const auto test = [&](std::uint32_t f) {
      const auto& t = m.triangles[f];
      const Vec3& a = m.vertices[t[0]];
      // No point of the triangle is nearer than its plane: a cheap rejection first.
      if (std::abs(m.normals[f].dot(xb - a)) >= range) return;
      if (distance_to_triangle(xb, a, m.vertices[t[1]], m.vertices[t[2]]) < range) emit(w, f);
    };
    const TriangleGrid& g = s.grids[w];
    if (range > g.reach) {  // not binned for this range (cannot happen through the Simulation)
      for (std::size_t f = 0; f < m.triangles.size(); ++f) test(static_cast<std::uint32_t>(f));
      continue;
    }
    const long long c = g.cell(xb);
    if (c < 0) continue;  // farther than the reach from every triangle
    for (Index k = g.start[c]; k < g.start[c + 1]; ++k) test(g.tris[k]);
  }
}

// Candidates of rows [first, n) in one pass: each thread visits a contiguous block of rows
// into its own buffer (with the row counts in s.offsets[i + 1]); then the counts become
// offsets from s.offsets[first] and the blocks are copied in row order. A particle's range is
// its radius, its skin (from the base skin and its level) and `range_extra`. old_run(i)
// returns the particle's previous candidates [begin, end), whose history carries over.
template <class Impl, class OldRun>
void collect_candidates(Impl& s, const ParticleStore& p, std::size_t first, double base_skin,
                        double range_extra, std::size_t expected, OldRun&& old_run) {
  const std::size_t n = p.size();
  const std::size_t rows = n - first;
  const int threads = rows >= kParallelMinParticles ? omp_get_max_threads() : 1;
  std::vector<std::vector<WallCandidate>> buffers(static_cast<std::size_t>(threads));
  // Blocks of about equal work: a particle that had mesh candidates (in the chute) costs a
  // few triangle tests per candidate, one far from the meshes a few primitive tests.
  std::vector<std::size_t> block_begin;
  split_by_cost(rows, threads, [&](std::size_t k) {
    const auto [old_begin, old_end] = old_run(first + k);
    constexpr double kRowCost = 1.0, kOldCandidateCost = 2.0;
    return kRowCost + kOldCandidateCost * double(old_end - old_begin);
  }, block_begin);
  for (auto& b : block_begin) b += first;
  bool short_team = false;  // fewer threads than asked for: thread 0 takes every row
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const bool all = omp_get_num_threads() != threads;
    if (t == 0) short_team = all;
    const std::size_t begin = all ? (t == 0 ? first : n) : block_begin[t];
    const std::size_t end = all ? n : block_begin[t + 1];
    std::vector<WallCandidate>& out = buffers[t];
    // About the block's share of the candidates expected (the last build's count), so that
    // the buffer is not grown and copied a dozen times on the way.
    if (rows > 0) out.reserve(expected * (end - begin) / rows + (end - begin) / 8 + 16);
    for (std::size_t i = begin; i < end; ++i) {
      // Not a structured binding: C++17 lets no lambda capture one (clang refuses it).
      const auto old = old_run(i);
      const WallCandidate* const old_begin = old.first;
      const WallCandidate* const old_end = old.second;
      const std::size_t before = out.size();
      const double range = p.radius[i] + particle_skin(base_skin, p.skin_level[i]) + range_extra;
      visit_candidates(s, p.x[i], range, [&](std::size_t w, std::size_t e) {
        WallCandidate c{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(e),
                        Vec3::Zero()};
        for (const WallCandidate* o = old_begin; o != old_end; ++o)
          if (o->wall == c.wall && o->element == c.element) {
            c.history = o->history;
            break;
          }
        out.push_back(c);
      });
      s.offsets[i + 1] = static_cast<Index>(out.size() - before);
    }
  }
  if (short_team) std::fill(block_begin.begin() + 1, block_begin.end(), n);
  for (std::size_t i = first; i < n; ++i) s.offsets[i + 1] += s.offsets[i];
  resize_by_little(s.candidates, s.offsets[n]);  // appends come every feed batch: no doubling
  for (std::size_t t = 0; t < buffers.size(); ++t)
    std::copy(buffers[t].begin(), buffers[t].end(),
              s.candidates.begin() + s.offsets[block_begin[t]]);
}

}  // namespace

void WallSet::set_radius_bound(double r_max_m) { impl().radius_bound_m = r_max_m; }

const std::vector<Index>& WallSet::candidate_offsets() const { return impl().offsets; }

std::size_t WallSet::candidate_rows() const {
  const Impl& s = impl();
  return s.built && !s.offsets.empty() ? s.offsets.size() - 1 : 0;
}

void WallSet::build_candidates(const ParticleStore& p, double skin_m,
                               const std::vector<Index>* previous_row) {
  Impl& s = impl();
  const std::size_t n = p.size();
  // The largest radius and the particles' box, threaded (a pass over the store per build).
  double r_max = s.radius_bound_m;
  Eigen::AlignedBox3d particle_box;
  const auto n_signed = static_cast<std::int64_t>(n);
#pragma omp parallel if (n >= kParallelMinParticles * 8)
  {
    double r_mine = r_max;
    Eigen::AlignedBox3d box_mine;
#pragma omp for schedule(static) nowait
    for (std::int64_t i = 0; i < n_signed; ++i) {
      r_mine = std::max(r_mine, p.radius[i]);
      box_mine.extend(p.x[i]);
    }
#pragma omp critical(burden_wall_candidates_box)
    {
      r_max = std::max(r_max, r_mine);
      particle_box.extend(box_mine);
    }
  }
  // Binned for the largest radius plus two of the widest skins: the range of a particle
  // appended before the next build (r + its skin + the walls' displacement since the build,
  // which stays below every particle's skin) is within it.
  const double widest = widest_skin(p, skin_m);
  const double reach = r_max + 2.0 * widest;

  s.grids.resize(s.walls.size());
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    WallData& wall = s.walls[w];
    place_wall(wall, s.time_s);
    wall.pose_at_build = wall.pose;
    if (wall.kind == WallKind::Mesh) {
      if (s.grids[w].reach < reach) s.grids[w] = build_grid(wall.body_mesh, reach);
    } else if (n > 0) {
      // Surface points that can touch a particle before the next rebuild lie within the
      // particles' box, grown by a radius and twice the widest skin (a skin of particle
      // motion, at most, plus the wall's own).
      wall.reach_centre = wall.pose.R.transpose() * (particle_box.center() - wall.pose.T);
      wall.reach_radius_m = 0.5 * particle_box.diagonal().norm() + r_max + 2.0 * widest;
    }
  }

  // The old lists: by the neighbor list's index map, or (without one) by global id.
  std::vector<Index> old_offsets = std::move(s.offsets);
  std::vector<WallCandidate> old = std::move(s.candidates);
  const std::size_t old_rows = s.built && !old_offsets.empty() ? old_offsets.size() - 1 : 0;
  std::vector<std::pair<ParticleId, Index>> old_rows_by_id;
  if (!previous_row && old_rows > 0) {
    old_rows_by_id.reserve(old_rows);
    for (std::size_t r = 0; r < old_rows; ++r)
      old_rows_by_id.push_back({s.row_id[r], static_cast<Index>(r)});
    std::sort(old_rows_by_id.begin(), old_rows_by_id.end());
  }
  const auto old_row_of = [&](std::size_t i) -> Index {
    if (previous_row) return (*previous_row)[i];
    const auto it = std::lower_bound(old_rows_by_id.begin(), old_rows_by_id.end(),
                                     std::pair<ParticleId, Index>{p.id[i], 0});
    return it != old_rows_by_id.end() && it->first == p.id[i] ? it->second : ~Index(0);
  };
  const auto old_run = [&](std::size_t i) -> std::pair<const WallCandidate*, const WallCandidate*> {
    const Index r = old_rows > 0 ? old_row_of(i) : ~Index(0);
    if (r >= old_rows) return {nullptr, nullptr};
    return {old.data() + old_offsets[r], old.data() + old_offsets[r + 1]};
  };

  grow_exactly(s.offsets, n + 1);
  s.offsets.assign(n + 1, 0);
  collect_candidates(s, p, 0, skin_m, 0.0, old.size(), old_run);
  grow_exactly(s.row_id, n);
  s.row_id.assign(p.id.begin(), p.id.end());
  s.built = true;
}

void WallSet::append_candidates(const ParticleStore& p, double skin_m) {
  Impl& s = impl();
  const std::size_t first = candidate_rows(), n = p.size();
  if (!s.built || first >= n) return;
  const double range_extra = max_displacement_since_build();
  grow_by_little(s.row_id, n);
  resize_by_little(s.offsets, n + 1, Index(0));
  collect_candidates(s, p, first, skin_m, range_extra, 0, [](std::size_t) {
    return std::pair<const WallCandidate*, const WallCandidate*>{nullptr, nullptr};
  });
  s.row_id.insert(s.row_id.end(), p.id.begin() + static_cast<std::ptrdiff_t>(first), p.id.end());
}

std::vector<std::pair<int, int>> WallSet::candidates_of(Index i) const {
  const Impl& s = impl();
  std::vector<std::pair<int, int>> out;
  if (!s.built || i + 1 >= s.offsets.size()) return out;
  for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k)
    out.push_back({static_cast<int>(s.candidates[k].wall),
                   static_cast<int>(s.candidates[k].element)});
  return out;
}

std::size_t WallSet::candidate_count() const { return impl().candidates.size(); }

std::size_t WallSet::triangle_candidates(Index i) const {
  const Impl& s = impl();
  if (!s.built || i + 1 >= s.offsets.size()) return 0;
  std::size_t n = 0;
  for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k)
    n += s.walls[s.candidates[k].wall].kind == WallKind::Mesh;
  return n;
}

}  // namespace burden::dem
