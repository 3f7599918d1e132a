#include "dem/parallel/bisection.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace burden::dem::parallel {

double Box::distance(const Vec3& x) const {
  // Per dimension the distance to the slab lo <= x < hi (an infinite side never counts).
  const Vec3 below = (lo - x).cwiseMax(0.0);
  const Vec3 above = (x - hi).cwiseMax(0.0);
  return (below + above).norm();
}

Bisection::Bisection() : nodes_(1), boxes_(1) { nodes_[0].part = 0; }

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Halvings of the cut search: each halves the interval between the cell's extremes, and the
// search stops earlier once the interval holds no double between its ends.
constexpr int kMaxHalvings = 200;

/// A cell still to be cut: its tree node, parts, first part number and bounds.
struct OpenCell {
  int node;
  int parts;
  int first_part;
  Box box;
};

}  // namespace

Bisection Bisection::build(const Vec3* x, const double* work, std::size_t n, int parts,
                           const Reduction& reduce) {
  if (parts < 1)
    throw std::invalid_argument(fmt::format("Bisection::build: parts = {}, expected >= 1", parts));
  Bisection b;
  b.boxes_.assign(parts, Box{});
  if (parts == 1) return b;
  b.nodes_[0].part = -1;
  std::vector<OpenCell> open{{0, parts, 0, Box{}}};
  std::vector<int> cell_of(n, 0);  // this rank's particles: index into `open`, -1 when placed
  while (!open.empty()) {
    const std::size_t m = open.size();
    // Extents (max of x and of -x) and work of every open cell, over all ranks.
    std::vector<double> extent(6 * m, -kInf), total(m, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const int c = cell_of[i];
      if (c < 0) continue;
      for (int d = 0; d < 3; ++d) {
        extent[6 * c + d] = std::max(extent[6 * c + d], x[i][d]);
        extent[6 * c + 3 + d] = std::max(extent[6 * c + 3 + d], -x[i][d]);
      }
      total[c] += work[i];
    }
    reduce.max(extent);
    reduce.sum(total);
    // Each cell is cut along its particles' longest extent; a cell without particles at the
    // middle of its bounds (or at 0 where they are open), which any cut serves.
    std::vector<int> dim(m, 0);
    std::vector<double> lo(m), hi(m), target(m);
    for (std::size_t c = 0; c < m; ++c) {
      double widest = -1.0;
      for (int d = 0; d < 3; ++d) {
        const double width = extent[6 * c + d] + extent[6 * c + 3 + d];
        if (width > widest) {
          widest = width;
          dim[c] = d;
        }
      }
      if (widest >= 0.0) {
        lo[c] = -extent[6 * c + 3 + dim[c]];
        hi[c] = extent[6 * c + dim[c]];
      } else {
        const Box& box = open[c].box;
        const double mid = std::isfinite(box.lo[0]) && std::isfinite(box.hi[0])
                               ? 0.5 * (box.lo[0] + box.hi[0])
                               : std::isfinite(box.lo[0]) ? box.lo[0]
                               : std::isfinite(box.hi[0]) ? box.hi[0] : 0.0;
        lo[c] = hi[c] = mid;
      }
      target[c] = total[c] * double(open[c].parts / 2) / double(open[c].parts);
    }
    // The cut: the smallest coordinate found with at least the target work below it, by
    // halving [lo, hi] on every rank in step (the same sums give the same decisions).
    for (int k = 0; k < kMaxHalvings; ++k) {
      std::vector<double> mid(m), below(m, 0.0);
      bool searching = false;
      for (std::size_t c = 0; c < m; ++c) {
        mid[c] = lo[c] + 0.5 * (hi[c] - lo[c]);
        searching |= mid[c] > lo[c] && mid[c] < hi[c];
      }
      if (!searching) break;
      for (std::size_t i = 0; i < n; ++i) {
        const int c = cell_of[i];
        if (c >= 0 && x[i][dim[c]] < mid[c]) below[c] += work[i];
      }
      reduce.sum(below);
      for (std::size_t c = 0; c < m; ++c) {
        if (!(mid[c] > lo[c] && mid[c] < hi[c])) continue;
        (below[c] < target[c] ? lo[c] : hi[c]) = mid[c];
      }
    }
    // Split each cell at hi: x < hi goes left.
    std::vector<OpenCell> next;
    std::vector<int> left_cell(m, -1), right_cell(m, -1);
    for (std::size_t c = 0; c < m; ++c) {
      const OpenCell& cell = open[c];
      const int left_parts = cell.parts / 2, right_parts = cell.parts - left_parts;
      // Through the index: emplace_back below may move the nodes.
      b.nodes_[cell.node].dim = dim[c];
      b.nodes_[cell.node].cut = hi[c];
      Box left_box = cell.box, right_box = cell.box;
      left_box.hi[dim[c]] = hi[c];
      right_box.lo[dim[c]] = hi[c];
      const OpenCell children[2] = {{0, left_parts, cell.first_part, left_box},
                                    {0, right_parts, cell.first_part + left_parts, right_box}};
      int ids[2];
      for (int s = 0; s < 2; ++s) {
        ids[s] = static_cast<int>(b.nodes_.size());
        b.nodes_.emplace_back();
        OpenCell child = children[s];
        child.node = ids[s];
        if (child.parts == 1) {
          b.nodes_[ids[s]].part = child.first_part;
          b.boxes_[child.first_part] = child.box;
        } else {
          (s == 0 ? left_cell : right_cell)[c] = static_cast<int>(next.size());
          next.push_back(child);
        }
      }
      b.nodes_[cell.node].left = ids[0];
      b.nodes_[cell.node].right = ids[1];
    }
    for (std::size_t i = 0; i < n; ++i) {
      const int c = cell_of[i];
      if (c >= 0) cell_of[i] = x[i][dim[c]] < hi[c] ? left_cell[c] : right_cell[c];
    }
    open = std::move(next);
  }
  return b;
}

int Bisection::owner(const Vec3& x) const {
  int k = 0;
  while (nodes_[k].dim >= 0) k = x[nodes_[k].dim] < nodes_[k].cut ? nodes_[k].left : nodes_[k].right;
  return nodes_[k].part;
}

void Bisection::parts_within(const Vec3& x, double reach, int self, std::vector<int>& out) const {
  collect(0, x, reach, self, out);
}

void Bisection::collect(int k, const Vec3& x, double reach, int self,
                        std::vector<int>& out) const {
  const Node& node = nodes_[k];
  if (node.dim < 0) {
    if (node.part != self && boxes_[node.part].distance(x) <= reach) out.push_back(node.part);
    return;
  }
  // A side is visited when its half-space comes within reach along the cut dimension; the
  // leaf then checks the whole distance.
  if (x[node.dim] - reach < node.cut) collect(node.left, x, reach, self, out);
  if (x[node.dim] + reach >= node.cut) collect(node.right, x, reach, self, out);
}

double imbalance(const Bisection& b, const Vec3* x, const double* work, std::size_t n,
                 const Reduction& reduce) {
  std::vector<double> per_part(b.parts(), 0.0);
  for (std::size_t i = 0; i < n; ++i) per_part[b.owner(x[i])] += work[i];
  reduce.sum(per_part);
  double total = 0.0, most = 0.0;
  for (const double w : per_part) {
    total += w;
    most = std::max(most, w);
  }
  return total > 0.0 ? most * b.parts() / total : 1.0;
}

}  // namespace burden::dem::parallel
