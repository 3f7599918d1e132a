#include "dem/neighbor/cell_index.hpp"

#include "dem/core/capacity.hpp"
#include "dem/neighbor/key_sort.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <limits>

namespace burden::dem {
namespace {

// Dense rows allowed per binned particle (and at least kMinRowCap): 4 bytes each.
constexpr double kMaxRowsPerParticle = 8.0;
constexpr double kMinRowCap = 4096.0;
// Cells along a row are numbered by an int32.
constexpr double kMaxCellsAlongRow = 2.0e9;
// Extra growth per try when the cap forces larger cells, so rounding cannot stall it.
constexpr double kCellGrowthMargin = 1.001;
// Fraction of the particles, per side and direction, that may lie outside the grid's box
// when the full bounding box would exceed the cap.
constexpr double kOutlierFraction = 1e-3;
// A row of the cell table is laid out densely (its empty cells stored too, so that a search
// indexes it instead of bisecting it) when that takes at most this many entries per occupied
// cell: the memory stays proportional to the particles.
constexpr double kMaxPaddingPerOccupiedCell = 4.0;
constexpr std::size_t kParallelMin = 4096;  // particles: below this one thread

/// Rows of a grid of `dims` cells with rows along axis `row`: the product of the other two.
double cross_cells(const std::array<double, 3>& dims, int row) {
  return dims[(row + 1) % 3] * dims[(row + 2) % 3];
}

/// Cells of edges h per direction that a box lo..hi needs, counted in double so that a huge
/// box cannot overflow before it is compared with the caps; true when both caps hold (rows
/// along axis `row`).
bool fits(const Vec3& lo, const Vec3& hi, const std::array<double, 3>& h, double row_cap,
          int row, std::array<double, 3>& dims) {
  for (int d = 0; d < 3; ++d) dims[d] = std::floor((hi[d] - lo[d]) / h[d]) + 1.0;
  return cross_cells(dims, row) <= row_cap && dims[row] <= kMaxCellsAlongRow;
}

}  // namespace

CellIndex::Box CellIndex::particle_box(const ParticleStore& p, const std::vector<char>* remove) {
  const auto n = static_cast<std::int64_t>(p.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo0 = kInf, lo1 = kInf, lo2 = kInf, hi0 = -kInf, hi1 = -kInf, hi2 = -kInf;
  std::int64_t kept = 0, bad = n;  // bad: the first particle with a non-finite position
#pragma omp parallel for schedule(static) if (n >= std::int64_t(kParallelMin)) \
    reduction(min : lo0, lo1, lo2, bad) reduction(max : hi0, hi1, hi2) reduction(+ : kept)
  for (std::int64_t i = 0; i < n; ++i) {
    if (remove && (*remove)[i]) continue;
    const Vec3& x = p.x[i];
    if (!x.allFinite()) {
      bad = std::min(bad, i);
      continue;
    }
    lo0 = std::min(lo0, x[0]);
    lo1 = std::min(lo1, x[1]);
    lo2 = std::min(lo2, x[2]);
    hi0 = std::max(hi0, x[0]);
    hi1 = std::max(hi1, x[1]);
    hi2 = std::max(hi2, x[2]);
    ++kept;
  }
  if (bad < n) {
    const Vec3& x = p.x[bad];
    throw InputError(fmt::format(
        "particle {} has a non-finite position ({}, {}, {}); the time step is probably too "
        "large for the contact stiffness",
        p.id[bad], x.x(), x.y(), x.z()));
  }
  Box b;
  b.lo = Vec3(lo0, lo1, lo2);
  b.hi = Vec3(hi0, hi1, hi2);
  b.n = static_cast<std::size_t>(kept);
  return b;
}

void CellIndex::place_grid(const ParticleStore& p, const Box& box, double cell_x_m,
                           double cell_yz_m, const std::vector<char>* remove) {
  const std::size_t n_all = p.size();
  const auto kept = [&](std::size_t i) { return !remove || !(*remove)[i]; };
  const std::size_t n = box.n;
  Vec3 lo = box.lo, hi = box.hi;
  const auto edge = [](double h) { return h > 0 && std::isfinite(h) ? h : 1.0; };
  h_ = {edge(cell_yz_m), edge(cell_yz_m), edge(cell_yz_m)};
  h_[row_] = edge(cell_x_m);
  const auto set_inverse = [&] {
    for (int d = 0; d < 3; ++d) inv_h_[d] = 1.0 / h_[d];
  };
  set_inverse();
  lo_ = Vec3::Zero();
  dims_ = {1, 1, 1};
  if (n == 0) return;
  const double row_cap = std::max(kMinRowCap, kMaxRowsPerParticle * double(n));
  std::array<double, 3> dims{};
  if (!fits(lo, hi, h_, row_cap, row_, dims)) {
    // A few strays far out must not coarsen the grid for the bulk: span it over the bulk
    // (quantiles per direction); the strays fall into the edge cells, which coord() clamps
    // to and gap() treats as unbounded.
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
  // Still too many (a sparse cloud): grow the cells until the caps hold.
  while (!fits(lo, hi, h_, row_cap, row_, dims)) {
    const double rows = cross_cells(dims, row_);
    if (!std::isfinite(rows) || !std::isfinite(dims[row_])) {  // wider than a double holds
      dims = {1.0, 1.0, 1.0};
      break;
    }
    const double grow = std::max(std::sqrt(rows / row_cap), dims[row_] / kMaxCellsAlongRow);
    for (double& h : h_) h *= std::max(grow, 1.0) * kCellGrowthMargin;
  }
  lo_ = lo;
  set_inverse();
  for (int d = 0; d < 3; ++d) dims_[d] = static_cast<std::int64_t>(dims[d]);
}

void CellIndex::choose_axes(const ParticleStore& p, const std::vector<char>* remove) {
  // Particles per layer of the cross edge along each axis; the axis of the smallest Σ count²
  // (the mean share of the particles that a layer picked by particle holds) varies slowest,
  // so the borders between the force loop's chunks run through thin layers and few contacts
  // cross them (ForceScratch::spill). Counted on the grid placed with rows along x: along x in layers
  // of the cross edge over the same box. A function of the positions alone: a restart orders
  // the store alike.
  const double h_c = h_[1];
  constexpr double kMaxLayers = 1.0e6;  // a sparse cloud: its far layers merge (a choice only)
  const auto lx = static_cast<std::size_t>(
      std::min(std::floor(double(dims_[0]) * h_[0] / h_c) + 1.0, kMaxLayers));
  const auto ny = static_cast<std::size_t>(dims_[1]), nz = static_cast<std::size_t>(dims_[2]);
  std::vector<std::uint32_t> layers(lx + ny + nz, 0);  // x layers, then y, then z
  const auto n = static_cast<std::int64_t>(p.size());
  const double inv_c = 1.0 / h_c;
#pragma omp parallel if (n >= std::int64_t(kParallelMin))
  {
    std::vector<std::uint32_t> mine(lx + ny + nz, 0);
#pragma omp for schedule(static) nowait
    for (std::int64_t i = 0; i < n; ++i) {
      if (remove && (*remove)[i]) continue;
      // Clamped in double first: a stray far out may give a layer beyond any integer.
      const double cx = std::floor((p.x[i][0] - lo_[0]) * inv_c);
      ++mine[!(cx > 0.0) ? 0 : cx >= double(lx - 1) ? lx - 1 : static_cast<std::size_t>(cx)];
      ++mine[lx + static_cast<std::size_t>(coord(p.x[i][1], 1))];
      ++mine[lx + ny + static_cast<std::size_t>(coord(p.x[i][2], 2))];
    }
#pragma omp critical(burden_cell_layers)
    for (std::size_t k = 0; k < layers.size(); ++k) layers[k] += mine[k];
  }
  const auto sum_sq = [&](std::size_t a, std::size_t b) {
    double q = 0.0;
    for (std::size_t k = a; k < b; ++k) q += double(layers[k]) * double(layers[k]);
    return q;
  };
  const double sq_x = sum_sq(0, lx), sq_y = sum_sq(lx, lx + ny), sq_z = sum_sq(lx + ny, lx + ny + nz);
  row_ = 0;
  slow_ = sq_y < sq_z ? 1 : 2;
  if (sq_x < std::min(sq_y, sq_z)) {
    // Rows along the longer of y and z: fewer rows in the dense table.
    slow_ = 0;
    row_ = double(dims_[1]) * h_[1] >= double(dims_[2]) * h_[2] ? 1 : 2;
  }
}

void CellIndex::sort_by_key(const ParticleStore& p, const std::vector<char>* remove) {
  // Keys (row, cell along it) of the kept particles, in store order (threaded by contiguous
  // blocks of the store), then the stable sort (key_sort.hpp): equal keys keep store order,
  // whatever the thread count.
  const std::size_t n_all = p.size();
  const int threads = n_all >= kParallelMin ? std::max(1, omp_get_max_threads()) : 1;
  std::vector<std::size_t> kept_before(std::size_t(threads) + 1, 0);  // before block t
  const int r = row_;
  const auto dx = static_cast<std::uint64_t>(dims_[row_]);
#pragma omp parallel num_threads(threads)
  {
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = n_all * t / team, hi = n_all * (t + 1) / team;
    std::size_t kept = 0;
    for (std::size_t i = lo; i < hi; ++i) kept += !remove || !(*remove)[i];
    kept_before[t + 1] = kept;
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t u = 0; u < team; ++u) kept_before[u + 1] += kept_before[u];
      order_.resize(kept_before[team]);
      keys_.resize(kept_before[team]);
    }
    for (std::size_t i = lo, k = kept_before[t]; i < hi; ++i) {
      if (remove && (*remove)[i]) continue;
      const Vec3& x = p.x[i];
      order_[k] = static_cast<Index>(i);
      keys_[k] = row_of(x) * dx + static_cast<std::uint64_t>(coord(x[r], r));
      ++k;
    }
  }
  stable_sort_by_key(keys_, order_, keys_tmp_, order_tmp_, threads);
}

void CellIndex::fill_rows() {
  const std::size_t n = keys_.size();
  const auto dx = static_cast<std::uint64_t>(dims_[row_]);
  const auto rows = static_cast<std::size_t>(dims_[fast_axis()] * dims_[slow_]);
  row_start_.assign(rows + 1, 0);
  cell_x_.clear();
  cell_begin_.clear();
  // One row at a time: its occupied cells, then, where the row is dense enough, the empty
  // cells between them as empty runs, so that a search indexes the row directly instead of
  // bisecting it (see for_each_cell_near).
  // The keys are sorted: a row's keys lie in [row dx, (row + 1) dx), so one division per row,
  // not two per particle (64-bit divisions were most of this pass).
  std::size_t k = 0;
  while (k < n) {
    const std::uint64_t row = keys_[k] / dx;
    const std::uint64_t row_key = row * dx, next_row_key = row_key + dx;
    const std::size_t first_cell = cell_x_.size();
    for (; k < n && keys_[k] < next_row_key; ++k) {
      if (cell_x_.size() > first_cell && keys_[k] == keys_[k - 1]) continue;
      cell_x_.push_back(static_cast<std::int32_t>(keys_[k] - row_key));
      cell_begin_.push_back(static_cast<Index>(k));
    }
    const std::size_t occupied = cell_x_.size() - first_cell;
    const std::int64_t x0 = cell_x_[first_cell], x1 = cell_x_.back();
    const auto extent = static_cast<std::size_t>(x1 - x0 + 1);
    if (extent > occupied && double(extent) <= kMaxPaddingPerOccupiedCell * double(occupied)) {
      // Lay the row out densely from x0 to x1: an empty cell is an empty run that starts
      // where the next occupied cell does.
      row_x_.assign(cell_x_.begin() + first_cell, cell_x_.end());
      row_begin_.assign(cell_begin_.begin() + first_cell, cell_begin_.end());
      cell_x_.resize(first_cell + extent);
      cell_begin_.resize(first_cell + extent);
      std::size_t next = occupied - 1;  // the occupied cell at or after x (walking down)
      for (std::size_t e = extent; e-- > 0;) {
        const auto x = static_cast<std::int32_t>(x0 + std::int64_t(e));
        if (next > 0 && row_x_[next - 1] >= x) --next;
        cell_x_[first_cell + e] = x;
        cell_begin_[first_cell + e] = row_begin_[next];
      }
    }
    row_start_[row + 1] = static_cast<Index>(cell_x_.size() - first_cell);
  }
  cell_begin_.push_back(static_cast<Index>(n));
  for (std::size_t r = 0; r < rows; ++r) row_start_[r + 1] += row_start_[r];
}

void CellIndex::build(const ParticleStore& p, double cell_x_m, double cell_yz_m,
                      const std::vector<char>* remove) {
  identity_ = false;
  row_ = 0;
  const Box box = particle_box(p, remove);
  place_grid(p, box, cell_x_m, cell_yz_m, remove);
  choose_axes(p, remove);
  if (row_ != 0) place_grid(p, box, cell_x_m, cell_yz_m, remove);  // the fine edge along the row
  sort_by_key(p, remove);
  fill_rows();
  // The keys are needed only while the table is filled: not kept (memory per particle).
  release(keys_);
  release(keys_tmp_);
  release(order_tmp_);
  release(row_x_);
  release(row_begin_);
}

void CellIndex::order_became_identity() {
  for (std::size_t k = 0; k < order_.size(); ++k) order_[k] = static_cast<Index>(k);
  identity_ = true;
}

std::size_t CellIndex::bytes() const {
  const auto held = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return held(order_) + held(row_start_) + held(cell_x_) + held(cell_begin_) + held(keys_) +
         held(keys_tmp_) + held(order_tmp_) + held(row_x_) + held(row_begin_);
}

double local_number_density(const ParticleStore& p, const std::vector<char>* remove,
                            double cell_m) {
  // Every stride-th particle by id; a few thousand samples are plenty for a mean.
  constexpr std::size_t kSamples = 4096;
  const std::size_t n = p.size();
  // The kept particles only: a restart rebuilds from the survivors alone, and must sample
  // the same ones.
  const auto kept = [&](std::size_t i) { return !remove || !(*remove)[i]; };
  const auto n_signed = static_cast<std::int64_t>(n);
  std::size_t n_kept = 0;
#pragma omp parallel for schedule(static) if (n >= kParallelMin) reduction(+ : n_kept)
  for (std::int64_t i = 0; i < n_signed; ++i) n_kept += kept(static_cast<std::size_t>(i));
  // A power of two, so that the test is a mask (a 64-bit modulo per particle cost more than
  // the rest of this function).
  std::uint64_t stride = 1;
  while (stride * kSamples < n_kept) stride *= 2;  // kSamples / 2 … kSamples samples
  const auto sampled = [&](std::size_t i) { return kept(i) && (p.id[i] & (stride - 1)) == 0; };
  std::size_t n_sampled = 0;
#pragma omp parallel for schedule(static) if (n >= kParallelMin) reduction(+ : n_sampled)
  for (std::int64_t i = 0; i < n_signed; ++i) n_sampled += sampled(static_cast<std::size_t>(i));
  // Open addressing, at most half full: cell key (hashed) -> samples in the cell.
  std::size_t slots = 16;
  while (slots < 2 * n_sampled) slots *= 2;
  std::vector<std::uint64_t> key(slots, 0);
  std::vector<std::uint32_t> count(slots, 0);
  const double inv = 1.0 / cell_m;
  std::uint64_t samples = 0, cellmates = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!sampled(i)) continue;
    std::uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (int d = 0; d < 3; ++d) {
      // Cells far out (or not finite: the grid's build rejects those) are clamped; they
      // only share a hash bucket, which changes an estimate, never a list.
      double c = std::floor(p.x[i][d] * inv);
      if (!(c > -4.0e18 && c < 4.0e18)) c = c > 0.0 ? 4.0e18 : -4.0e18;
      h = (h ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(c))) * 0xff51afd7ed558ccdULL;
      h ^= h >> 33;
    }
    h |= 1;  // 0 marks an empty slot
    std::size_t s = h & (slots - 1);
    while (key[s] != 0 && key[s] != h) s = (s + 1) & (slots - 1);
    key[s] = h;
    cellmates += count[s]++;  // the earlier samples in its cell: Σ_cells c (c − 1) / 2 in all
    ++samples;
  }
  if (samples == 0) return 0.0;
  // Others in a sample's cell, Σ c (c − 1) / Σ c; each sample stands for `stride` particles.
  return 2.0 * double(cellmates) / double(samples) * double(stride) / (cell_m * cell_m * cell_m);
}

}  // namespace burden::dem
