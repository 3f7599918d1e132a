#include "dem/neighbor/neighbor_list.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>

namespace burden::dem {
namespace {

// The grid holds at most this many cells per particle (and at least kMinCellCap), so a
// particle far from the others grows the cell size instead of the memory.
constexpr double kMaxCellsPerParticle = 8.0;
constexpr double kMinCellCap = 4096.0;
// Extra growth per step when the cell cap forces larger cells, so rounding cannot stall it.
constexpr double kCellGrowthMargin = 1.001;
// Fraction of the particles, per side and direction, that may lie outside the grid's box
// when the full bounding box would exceed the cell cap (see Grid::around).
constexpr double kOutlierFraction = 1e-3;
// Relative padding of the search reach: the cell range only has to contain every partner;
// the exact decision is the distance test, shared with the brute-force reference.
constexpr double kReachPad = 1e-9;

/// The pair {i, j} belongs to the row of i: larger radius owns, equal radii -> smaller id.
inline bool owns(double r_i, ParticleId id_i, double r_j, ParticleId id_j) {
  return r_i > r_j || (r_i == r_j && id_i < id_j);
}

/// Centre distance < r_owner + r_partner + skin, written once so that the list and the
/// brute-force reference round identically.
inline bool within_reach(const Vec3& x_owner, const Vec3& x_partner, double r_owner,
                         double r_partner, double skin) {
  const double cut = r_owner + r_partner + skin;
  return (x_partner - x_owner).squaredNorm() < cut * cut;
}

}  // namespace

/// Row-major cell grid (x fastest) spanning the particles' bounding box of one build.
struct NeighborList::Grid {
  Vec3 lo = Vec3::Zero();
  double h = 1.0;                      // cell edge [m]
  std::array<std::int64_t, 3> dims{};  // cells per direction, each >= 1

  std::int64_t cells() const { return dims[0] * dims[1] * dims[2]; }

  /// Grid over the particles' bounding box with cells of the smallest interaction range,
  /// 2 r_min + skin, grown only when the box would need more cells than the cap. Particles
  /// flagged in `remove` (may be null) are left out.
  static Grid around(const ParticleStore& p, double skin, const std::vector<char>* remove);

  /// Cell coordinate of position `x` along `d`, clamped to the grid: far-out query points and
  /// stray particles outside the box map to edge cells instead of overflowing.
  std::int64_t coord(double x, int d) const {
    const double c = std::floor((x - lo[d]) / h);
    if (!(c > 0.0)) return 0;
    return c >= double(dims[d] - 1) ? dims[d] - 1 : std::int64_t(c);
  }
  std::int64_t cell(const Vec3& x) const {
    return coord(x[0], 0) + dims[0] * (coord(x[1], 1) + dims[1] * coord(x[2], 2));
  }
  /// Distance from `x` to the slab of cells `c` along `d`; the edge slabs extend to infinity
  /// because clamped particles may lie outside the box.
  double gap(double x, std::int64_t c, int d) const {
    const double below = c == 0 ? 0.0 : lo[d] + double(c) * h - x;
    const double above = c == dims[d] - 1 ? 0.0 : x - (lo[d] + double(c + 1) * h);
    return std::max({0.0, below, above});
  }
};

namespace {

/// Cells of edge `h` that a box lo..hi needs, counted in double so that a huge box cannot
/// overflow before it is compared with the cap.
double cells_needed(const Vec3& lo, const Vec3& hi, double h, std::array<double, 3>& dims) {
  for (int d = 0; d < 3; ++d) dims[d] = std::floor((hi[d] - lo[d]) / h) + 1.0;
  return dims[0] * dims[1] * dims[2];
}

}  // namespace

NeighborList::Grid NeighborList::Grid::around(const ParticleStore& p, double skin,
                                              const std::vector<char>* remove) {
  Grid g;
  const std::size_t n_all = p.size();
  const auto kept = [&](std::size_t i) { return !remove || !(*remove)[i]; };
  std::size_t n = 0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double r_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n_all; ++i) {
    if (!kept(i)) continue;
    if (!p.x[i].allFinite())
      throw InputError(fmt::format(
          "particle {} has a non-finite position ({}, {}, {}); the time step is probably too "
          "large for the contact stiffness",
          p.id[i], p.x[i].x(), p.x[i].y(), p.x[i].z()));
    lo = lo.cwiseMin(p.x[i]);
    hi = hi.cwiseMax(p.x[i]);
    r_min = std::min(r_min, p.radius[i]);
    ++n;
  }
  if (n == 0) {  // one cell, so that lookups stay in range
    g.dims = {1, 1, 1};
    return g;
  }
  // Cell indices are stored as Index too, so the cap also keeps them in range.
  const double cap = std::min(double(std::numeric_limits<Index>::max() - 1),
                              std::max(kMinCellCap, kMaxCellsPerParticle * double(n)));
  g.h = 2.0 * r_min + skin;
  std::array<double, 3> dims{};
  if (cells_needed(lo, hi, g.h, dims) > cap) {
    // A few stray particles must not coarsen the grid for the bulk: span the grid over the
    // bulk (quantiles per direction) and let the strays fall into the edge cells, which
    // coord() clamps to and gap() treats as unbounded.
    const auto k = static_cast<std::size_t>(kOutlierFraction * double(n - 1));
    std::vector<double> c;
    c.reserve(n);
    for (int d = 0; d < 3; ++d) {
      c.clear();
      for (std::size_t i = 0; i < n_all; ++i)
        if (kept(i)) c.push_back(p.x[i][d]);
      std::nth_element(c.begin(), c.begin() + k, c.end());
      lo[d] = c[k];
      std::nth_element(c.begin(), c.end() - 1 - k, c.end());
      hi[d] = c[n - 1 - k];
    }
  }
  // Still too many cells (a sparse cloud): grow the cells until the cap holds.
  for (double cells = cells_needed(lo, hi, g.h, dims); !(cells <= cap);
       cells = cells_needed(lo, hi, g.h, dims)) {
    if (!std::isfinite(cells)) {  // box wider than a double can hold: one cell for all
      dims = {1.0, 1.0, 1.0};
      break;
    }
    g.h *= std::cbrt(cells / cap) * kCellGrowthMargin;
  }
  g.lo = lo;
  for (int d = 0; d < 3; ++d) g.dims[d] = static_cast<std::int64_t>(dims[d]);
  return g;
}

NeighborList::NeighborList(double skin_m) : skin_(skin_m) {}
NeighborList::~NeighborList() = default;
NeighborList::NeighborList(NeighborList&&) noexcept = default;
NeighborList& NeighborList::operator=(NeighborList&&) noexcept = default;

void NeighborList::bin(const ParticleStore& p, const Grid& g, const std::vector<char>* remove) {
  const std::size_t n = p.size();
  const auto cells = static_cast<std::size_t>(g.cells());
  constexpr Index kRemoved = ~Index(0);
  cell_of_.resize(n);
  cell_start_.assign(cells + 1, 0);
  const auto n_signed = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) if (n >= 4096)
  for (std::int64_t i = 0; i < n_signed; ++i)
    cell_of_[i] = remove && (*remove)[i] ? kRemoved : static_cast<Index>(g.cell(p.x[i]));
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (cell_of_[i] != kRemoved) {
      ++cell_start_[cell_of_[i] + 1];
      ++kept;
    }
  std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
  // Counting sort, stable: within a cell the particles keep their store order. cell_start_[c]
  // serves as the fill cursor of cell c and ends as the start of cell c + 1; shift it back.
  sorted_.resize(kept);
  for (std::size_t i = 0; i < n; ++i)
    if (cell_of_[i] != kRemoved) sorted_[cell_start_[cell_of_[i]]++] = static_cast<Index>(i);
  for (std::size_t c = cells; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;
}

void NeighborList::map_previous_rows(const ParticleStore& p,
                                     const std::vector<Index>& old_index,
                                     std::size_t old_rows, bool layout_known) {
  const std::size_t n = p.size();
  previous_row_.assign(n, kNoRow);
  if (old_rows == 0) return;
  if (layout_known) {
    // The store before this build was the listed rows plus appended particles, in order.
    for (std::size_t k = 0; k < n; ++k)
      if (old_index[k] < old_rows) previous_row_[k] = old_index[k];
    return;
  }
  // The store was re-sorted or compacted behind the list's back: match the global ids.
  std::vector<std::pair<ParticleId, Index>> rows;
  rows.reserve(old_rows);
  for (std::size_t r = 0; r < old_rows; ++r) rows.push_back({id_at_build_[r], Index(r)});
  std::sort(rows.begin(), rows.end());
  for (std::size_t k = 0; k < n; ++k) {
    const auto it =
        std::lower_bound(rows.begin(), rows.end(), std::pair<ParticleId, Index>{p.id[k], 0});
    if (it != rows.end() && it->first == p.id[k]) previous_row_[k] = it->second;
  }
}

void NeighborList::carry_history() {
  history_.assign(partner_.size(), Vec3::Zero());
  if (old_partner_.empty()) return;
  const auto n = static_cast<std::int64_t>(rows());
  // Entry of the old row `row` whose partner is `partner`, or null.
  const auto old_entry = [&](Index row, Index partner) -> const Vec3* {
    for (Index e = old_offsets_[row]; e < old_offsets_[row + 1]; ++e)
      if (old_partner_[e] == partner) return &old_history_[e];
    return nullptr;
  };
#pragma omp parallel for schedule(static) if (n >= 4096)
  for (std::int64_t i = 0; i < n; ++i) {
    const Index oi = previous_row_[i];
    if (oi == kNoRow) continue;
    for (Index e = offsets_[i]; e < offsets_[i + 1]; ++e) {
      const Index oj = previous_row_[partner_[e]];
      if (oj == kNoRow) continue;
      // The pair was listed in the row of either particle (an appended particle's row may
      // hold a pair the ownership rule gives to its partner): ξ seen by j is −ξ seen by i.
      if (const Vec3* h = old_entry(oi, oj)) {
        history_[e] = *h;
      } else if (const Vec3* h_ji = old_entry(oj, oi)) {
        history_[e] = -*h_ji;
      }
    }
  }
}

void NeighborList::search(const ParticleStore& p, const Grid& g) {
  const std::size_t n = p.size();
  const double skin = skin_;
  offsets_.assign(n + 1, 0);
  partner_.clear();
  thread_partner_.resize(std::max(1, omp_get_max_threads()));
  std::uint64_t checks = 0;
  bool overflow = false;  // more pairs than the 32-bit CSR offsets can count
#pragma omp parallel reduction(+ : checks)
  {
    // Each thread owns one contiguous block of rows; blocks are concatenated in row order,
    // so the list does not depend on the thread count.
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    std::vector<Index>& out = t == 0 ? partner_ : thread_partner_[t];
    out.clear();
    // Raw pointers: the pushes into `out` would otherwise make the compiler reload the
    // arrays' data pointers for every candidate.
    const Vec3* X = p.x.data();
    const double* R = p.radius.data();
    const ParticleId* ids = p.id.data();
    const Index* sorted = sorted_.data();
    const Index* cell_start = cell_start_.data();
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 xi = X[i];
      const double ri = R[i];
      const ParticleId idi = ids[i];
      // Partners are no larger than i, so none lies beyond 2 r_i + skin.
      const double reach = (2.0 * ri + skin) * (1.0 + kReachPad);
      const std::size_t before = out.size();
      std::array<std::int64_t, 3> c0{}, c1{};
      for (int d = 0; d < 3; ++d) {
        c0[d] = g.coord(xi[d] - reach, d);
        c1[d] = g.coord(xi[d] + reach, d);
      }
      for (std::int64_t cz = c0[2]; cz <= c1[2]; ++cz) {
        const double dz = g.gap(xi[2], cz, 2);
        for (std::int64_t cy = c0[1]; cy <= c1[1]; ++cy) {
          const double dy = g.gap(xi[1], cy, 1);
          if (dy * dy + dz * dz >= reach * reach) continue;
          // Cells c0[0]..c1[0] of this row are contiguous in the sorted order.
          const std::int64_t base = g.dims[0] * (cy + g.dims[1] * cz);
          const Index k0 = cell_start[base + c0[0]], k1 = cell_start[base + c1[0] + 1];
          checks += k1 - k0;
          for (Index k = k0; k < k1; ++k) {
            const Index j = sorted[k];
            const double rj = R[j];
            if (rj > ri || !owns(ri, idi, rj, ids[j])) continue;
            if (within_reach(xi, X[j], ri, rj, skin)) out.push_back(j);
          }
        }
      }
      offsets_[i + 1] = static_cast<Index>(out.size() - before);
    }
#pragma omp barrier
#pragma omp single
    {
      std::uint64_t total = 0;
      for (std::size_t i = 1; i <= n; ++i) total += offsets_[i];
      overflow = total > std::numeric_limits<Index>::max();
      if (!overflow) {
        std::partial_sum(offsets_.begin(), offsets_.end(), offsets_.begin());
        partner_.resize(offsets_[n]);  // keeps thread 0's block, which is the prefix
      }
    }
    if (t != 0 && !overflow)
      std::copy(out.begin(), out.end(), partner_.begin() + offsets_[begin]);
  }
  last_build_checks_ = checks;
  if (overflow)
    throw InputError(fmt::format("neighbor list of {} particles exceeds {} pairs; use a smaller "
                                 "skin or fewer particles",
                                 n, std::numeric_limits<Index>::max()));
}

void NeighborList::build(ParticleStore& p, bool resort, const std::vector<char>* remove) {
  if (!(skin_ >= 0.0) || !std::isfinite(skin_))
    throw InputError(fmt::format("neighbor-list skin must be a finite length >= 0 m, got {}",
                                 skin_));
  if (p.size() >= std::numeric_limits<Index>::max())
    throw InputError(fmt::format("neighbor list supports fewer than {} particles, got {}",
                                 std::numeric_limits<Index>::max(), p.size()));
  if (remove && remove->size() != p.size())
    throw std::logic_error("NeighborList::build: removal mask does not match the store");
  const bool layout_known = can_append(p);
  const std::size_t old_rows = built_ ? rows() : 0;
  const bool removing = remove && std::find(remove->begin(), remove->end(), char(1)) != remove->end();

  // old_index[k]: the index, before this build, of the particle now at k.
  std::vector<Index> old_index;
  if (removing && !resort) {
    // Compact in store order first; the grid is then binned over the survivors.
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!(*remove)[i]) old_index.push_back(static_cast<Index>(i));
    p.permute(old_index);
  }
  const std::vector<char>* mask = removing && resort ? remove : nullptr;
  const Grid g = Grid::around(p, skin_, mask);
  cell_size_m_ = g.h;
  bin(p, g, mask);

  if (resort) {
    bool identity = sorted_.size() == p.size();
    for (std::size_t k = 0; k < sorted_.size() && identity; ++k) identity = sorted_[k] == k;
    if (!identity) {
      // The store is now in cell order, so the cell ranges of cell_start_ index it directly.
      p.permute(sorted_);
      old_index = sorted_;
      std::iota(sorted_.begin(), sorted_.end(), Index(0));
    }
  }
  if (old_index.empty()) {
    old_index.resize(p.size());
    std::iota(old_index.begin(), old_index.end(), Index(0));
  }
  map_previous_rows(p, old_index, old_rows, layout_known);

  offsets_.swap(old_offsets_);
  partner_.swap(old_partner_);
  history_.swap(old_history_);
  search(p, g);
  carry_history();
  old_partner_.clear();
  old_history_.clear();

  x_at_build_ = p.x;
  id_at_build_ = p.id;
  generation_at_build_ = p.generation();
  layout_at_build_ = p.layout();
  r_max_ = p.empty() ? 0.0 : *std::max_element(p.radius.begin(), p.radius.end());
  grid_ = std::make_unique<Grid>(g);
  built_ = true;
  ++builds_;
}

void NeighborList::append(const ParticleStore& p, double drift_m) {
  if (!can_append(p)) throw std::logic_error("NeighborList::append: the list is stale");
  const std::size_t first = rows(), last = p.size();
  if (first == last) return;
  const Grid& g = *grid_;
  const double skin = skin_;
  const double drift = std::isfinite(drift_m) ? std::max(0.0, drift_m) : 0.0;
  double r_max_new = 0.0;
  for (std::size_t n = first; n < last; ++n) r_max_new = std::max(r_max_new, p.radius[n]);
  for (std::size_t n = first; n < last; ++n) {
    const Vec3& xn = p.x[n];
    const double rn = p.radius[n];
    const std::size_t before = partner_.size();
    // A listed particle j has moved up to `drift` since the build and may move skin/2 more
    // (from its build position) before the next rebuild check fires; n may move skin/2 from
    // here. So any j closer than r_n + r_j + skin + drift now may touch n before then.
    const double reach = (rn + r_max_ + skin + drift) * (1.0 + kReachPad) + drift;
    std::array<std::int64_t, 3> c0{}, c1{};
    for (int d = 0; d < 3; ++d) {
      c0[d] = g.coord(xn[d] - reach, d);
      c1[d] = g.coord(xn[d] + reach, d);
    }
    for (std::int64_t cz = c0[2]; cz <= c1[2]; ++cz) {
      const double dz = g.gap(xn[2], cz, 2);
      for (std::int64_t cy = c0[1]; cy <= c1[1]; ++cy) {
        const double dy = g.gap(xn[1], cy, 1);
        if (dy * dy + dz * dz >= reach * reach) continue;
        const std::int64_t base = g.dims[0] * (cy + g.dims[1] * cz);
        const Index k0 = cell_start_[base + c0[0]], k1 = cell_start_[base + c1[0] + 1];
        for (Index k = k0; k < k1; ++k) {
          const Index j = sorted_[k];
          if (within_reach(xn, p.x[j], rn, p.radius[j], skin + drift)) partner_.push_back(j);
        }
      }
    }
    // The other particles of this batch: few, so directly.
    for (std::size_t m = n + 1; m < last; ++m)
      if (within_reach(xn, p.x[m], rn, p.radius[m], skin + drift))
        partner_.push_back(static_cast<Index>(m));
    offsets_.push_back(offsets_.back() + static_cast<Index>(partner_.size() - before));
  }
  history_.resize(partner_.size(), Vec3::Zero());
  x_at_build_.insert(x_at_build_.end(), p.x.begin() + first, p.x.end());
  id_at_build_.insert(id_at_build_.end(), p.id.begin() + first, p.id.end());
  r_max_ = std::max(r_max_, r_max_new);
  generation_at_build_ = p.generation();
  ++appends_;
}

bool NeighborList::needs_rebuild(const ParticleStore& p) const {
  if (p.generation() != generation_at_build_ || p.size() != x_at_build_.size()) return true;
  return max_displacement(p) > 0.5 * skin_;
}

double NeighborList::max_displacement(const ParticleStore& p) const {
  if (p.generation() != generation_at_build_ || p.size() != x_at_build_.size())
    return std::numeric_limits<double>::infinity();
  const auto n = static_cast<std::int64_t>(p.size());
  double max_sq = 0.0;
#pragma omp parallel for reduction(max : max_sq) schedule(static)
  for (std::int64_t i = 0; i < n; ++i)
    max_sq = std::max(max_sq, (p.x[i] - x_at_build_[i]).squaredNorm());
  return std::sqrt(max_sq);
}

std::size_t NeighborList::bytes() const {
  const auto held = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t total = held(offsets_) + held(partner_) + held(history_) + held(x_at_build_) +
                      held(id_at_build_) + held(cell_start_) + held(cell_of_) + held(sorted_) +
                      held(previous_row_) + held(old_offsets_) + held(old_partner_) +
                      held(old_history_) + held(thread_partner_);
  for (const auto& buffer : thread_partner_) total += held(buffer);
  return total;
}

std::vector<std::pair<ParticleId, ParticleId>> brute_force_pairs(const ParticleStore& p,
                                                                 double skin_m) {
  std::vector<std::pair<ParticleId, ParticleId>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j)
      if (i != j && owns(p.radius[i], p.id[i], p.radius[j], p.id[j]) &&
          within_reach(p.x[i], p.x[j], p.radius[i], p.radius[j], skin_m))
        out.emplace_back(p.id[i], p.id[j]);
  return out;
}

}  // namespace burden::dem
