#pragma once
// Particles binned on a uniform grid of box cells (one edge along the row axis, another
// across), stored as rows along the row axis (x, unless x is the slow axis below): a dense
// array over the rows of the particles' bounding box, and in each row its occupied cells
// (sorted along the row; a row dense enough also holds the empty cells between them, so that
// a search indexes it). The memory therefore follows the particle count
// and the box's cross-section, not its volume: a charging case's stream — a feeder pipe, a
// chute and a jet spread over a furnace top of several cubic metres — keeps cells as fine as
// the search wants (NeighborList chooses the edges) instead of the ~3-4× coarser ones a dense
// array of cells capped at a few cells per particle had to take.
//
// Order: the binned particles sorted by (row, cell along the row) — a stable radix sort
// (key_sort.hpp), so a cell keeps its particles in store order and nothing depends on the thread
// count. The cells of a row segment are then one contiguous run of that order, and
// consecutive particles search the same few rows, which stay in cache. The rows are numbered
// along the axis that spreads the particles over the most layers last (slow_axis()): a
// thread's contiguous block of the store then meets its neighbour's in one thin layer, not in
// a thick one. That axis may be x (a trough's flow is 30 layers long, 7 wide and a few deep):
// the rows then run along the longer of y and z. The choice depends on the positions alone,
// so the order is the same for any thread count.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/core/types.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

class CellIndex {
 public:
  /// Bins the particles not flagged in `remove` (may be null) into cells of edge `cell_x_m`
  /// along the row axis and `cell_yz_m` across
  /// over their bounding box. The cells grow only if the box would need more rows than a few
  /// per particle; a few strays far out then fall into the edge cells instead (see gap()).
  /// Throws InputError for a non-finite position.
  void build(const ParticleStore& p, double cell_x_m, double cell_yz_m,
             const std::vector<char>* remove);

  /// Edges of the cells along x, y and z [m] (the two across the rows equal).
  const std::array<double, 3>& cell_edges() const { return h_; }
  /// The axis the rows run along (0: x, 1: y, 2: z): x unless x is the slow axis.
  int row_axis() const { return row_; }
  /// The axis whose cell index varies slowest along the order; the third (fast_axis())
  /// numbers the rows within one of its layers.
  int slow_axis() const { return slow_; }
  int fast_axis() const { return 3 - row_ - slow_; }
  /// Store indices of the binned particles in cell order.
  const std::vector<Index>& order() const { return order_; }
  /// The store was permuted by order(): from now on position k of the order is index k.
  void order_became_identity();
  bool order_is_identity() const { return identity_; }

  /// Calls visit(k0, k1) with runs [k0, k1) of order() that together hold the particles of
  /// every cell with a point within `reach` of x (one run per row segment; rows by
  /// slow_axis(), then fast_axis()).
  template <class Visit>
  void for_each_cell_near(const Vec3& x, double reach, Visit&& visit) const;

  std::size_t bytes() const;

 private:
  Vec3 lo_ = Vec3::Zero();
  std::array<double, 3> h_{1.0, 1.0, 1.0};
  std::array<double, 3> inv_h_{1.0, 1.0, 1.0};  // 1 / h_: a multiply instead of a division
  std::array<std::int64_t, 3> dims_{1, 1, 1};  // cells per direction
  int row_ = 0;                                 // see row_axis()
  int slow_ = 2;                                // see slow_axis()
  bool identity_ = false;                       // order_[k] == k for every k
  std::vector<Index> order_;
  // Per row: its first cell in cell_x_/cell_begin_; + end sentinel. A row holds its
  // occupied cells in order along it, and where that costs little memory also the empty
  // cells between them (then its indices are consecutive and a search indexes it directly).
  std::vector<Index> row_start_;
  std::vector<std::int32_t> cell_x_;  // per stored cell: its index along the row
  std::vector<Index> cell_begin_;   // per stored cell: its first position in order_; + end
  // Scratch of the sort (released after each build).
  std::vector<std::uint64_t> keys_, keys_tmp_;
  std::vector<Index> order_tmp_;
  std::vector<std::int32_t> row_x_;  // one row's occupied cells while it is laid out densely
  std::vector<Index> row_begin_;

  /// The bounding box of the particles not flagged in `remove`, and their count; throws
  /// InputError for a non-finite position.
  struct Box {
    Vec3 lo, hi;
    std::size_t n = 0;
  };
  static Box particle_box(const ParticleStore& p, const std::vector<char>* remove);
  void place_grid(const ParticleStore& p, const Box& box, double cell_x_m, double cell_yz_m,
                  const std::vector<char>* remove);
  void choose_axes(const ParticleStore& p, const std::vector<char>* remove);
  template <int R, int S, class Visit>
  void visit_rows(const Vec3& x, double reach, Visit& visit) const;
  std::uint64_t row_of(const Vec3& x) const {
    const int f = fast_axis();
    return static_cast<std::uint64_t>(coord(x[f], f) + dims_[f] * coord(x[slow_], slow_));
  }
  void sort_by_key(const ParticleStore& p, const std::vector<char>* remove);
  void fill_rows();

  std::int64_t coord(double x, int d) const {
    const double c = std::floor((x - lo_[d]) * inv_h_[d]);
    if (!(c > 0.0)) return 0;
    return c >= double(dims_[d] - 1) ? dims_[d] - 1 : std::int64_t(c);
  }
  /// Distance from x to the slab of cells c along d; the edge slabs extend to infinity
  /// because clamped particles may lie outside the box.
  double gap(double x, std::int64_t c, int d) const {
    const double below = c == 0 ? 0.0 : lo_[d] + double(c) * h_[d] - x;
    const double above = c == dims_[d] - 1 ? 0.0 : x - (lo_[d] + double(c + 1) * h_[d]);
    return std::max({0.0, below, above});
  }
};

template <class Visit>
void CellIndex::for_each_cell_near(const Vec3& x, double reach, Visit&& visit) const {
  // The axes as constants: with a run-time axis the row loop indexed every array by it.
  switch (3 * row_ + slow_) {
    case 1: return visit_rows<0, 1>(x, reach, visit);
    case 2: return visit_rows<0, 2>(x, reach, visit);
    case 3: return visit_rows<1, 0>(x, reach, visit);
    case 5: return visit_rows<1, 2>(x, reach, visit);
    case 6: return visit_rows<2, 0>(x, reach, visit);
    default: return visit_rows<2, 1>(x, reach, visit);
  }
}

template <int R, int S, class Visit>
void CellIndex::visit_rows(const Vec3& x, double reach, Visit& visit) const {
  constexpr int F = 3 - R - S;
  if (row_start_.empty()) return;
  std::array<std::int64_t, 3> c0{}, c1{};
  for (int d = 0; d < 3; ++d) {
    c0[d] = coord(x[d] - reach, d);
    c1[d] = coord(x[d] + reach, d);
  }
  const double reach2 = reach * reach;
  const std::int32_t* cx = cell_x_.data();
  for (std::int64_t cs = c0[S]; cs <= c1[S]; ++cs) {
    const double ds = gap(x[S], cs, S);
    for (std::int64_t cf = c0[F]; cf <= c1[F]; ++cf) {
      const double df = gap(x[F], cf, F);
      if (df * df + ds * ds >= reach2) continue;
      const std::int64_t row = cf + dims_[F] * cs;
      Index u0 = row_start_[row], u1 = row_start_[row + 1];
      if (u0 == u1) continue;
      // The row's cells with c0x <= x index <= c1x: by index where the row is laid out
      // densely, else by a short scan or a bisection.
      const std::int32_t x_first = cx[u0];
      if (std::int64_t(cx[u1 - 1]) - x_first == std::int64_t(u1 - u0) - 1) {
        const std::int64_t n_cells = u1 - u0;
        const std::int64_t a = std::clamp<std::int64_t>(c0[R] - x_first, 0, n_cells);
        const std::int64_t b = std::clamp<std::int64_t>(c1[R] - x_first + 1, 0, n_cells);
        u1 = u0 + Index(b);
        u0 = u0 + Index(a);
      } else if (constexpr Index kLinear = 8; u1 - u0 <= kLinear) {
        while (u0 < u1 && cx[u0] < c0[R]) ++u0;
        while (u1 > u0 && cx[u1 - 1] > c1[R]) --u1;
      } else {
        u0 = Index(std::lower_bound(cx + u0, cx + u1, std::int32_t(c0[R])) - cx);
        u1 = Index(std::upper_bound(cx + u0, cx + u1, std::int32_t(c1[R])) - cx);
      }
      if (u0 < u1) visit(cell_begin_[u0], cell_begin_[u1]);
    }
  }
}

/// The number density the particles not flagged in `remove` see around themselves [1/m³]:
/// the mean count of other particles in a particle's cube of edge `cell_m`, over the cube's
/// volume. Taken on a sample of the particles chosen by global id, so it neither depends on
/// the store's order nor costs a sort.
double local_number_density(const ParticleStore& p, const std::vector<char>* remove,
                            double cell_m);

}  // namespace burden::dem
