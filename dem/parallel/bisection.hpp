#pragma once
// Recursive coordinate bisection (RCB) of the particles' work into one subdomain per rank, the
// load balance of the domain-decomposed DEM (issue 10; docs/parallel.md). A charging stream
// moves with the chute, so the cuts follow the particles, not a fixed grid: each cut halves
// the work of its cell (in proportion to the ranks on either side) along the cell's longest
// extent, and the run re-cuts when the imbalance grows.
//
// The cells tile all space (the outer faces are at infinity), so every point has exactly one
// owner, however far a particle flies. The build is collective: every rank passes its own
// particles and a Reduction that combines partial sums over all ranks, and every rank gets
// the same tree. With one rank the Reduction does nothing (SerialReduction).
#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

#include "dem/core/types.hpp"

namespace burden::dem::parallel {

/// Combines per-rank partial values over every rank, in place: element-wise sums and maxima.
/// Each rank calls the same methods in the same order with vectors of the same length.
class Reduction {
 public:
  virtual ~Reduction() = default;
  virtual void sum(std::vector<double>& values) const = 0;
  virtual void max(std::vector<double>& values) const = 0;
};

/// One rank: the partial values are already the totals.
class SerialReduction final : public Reduction {
 public:
  void sum(std::vector<double>&) const override {}
  void max(std::vector<double>&) const override {}
};

/// An axis-aligned cell: lo <= x < hi in each dimension (infinite where a side is open).
struct Box {
  Vec3 lo = Vec3::Constant(-std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(std::numeric_limits<double>::infinity());
  bool contains(const Vec3& x) const {
    return (x.array() >= lo.array()).all() && (x.array() < hi.array()).all();
  }
  /// Euclidean distance from x to the cell (0 inside).
  double distance(const Vec3& x) const;
};

class Bisection {
 public:
  /// One part holding all space.
  Bisection();

  /// Cuts all space into `parts` cells of (nearly) equal work: the work `work[i]` of this
  /// rank's particle at `x[i]` (n of them; another rank passes its own), summed over ranks by
  /// `reduce`. A cell of k parts is cut at the work quantile floor(k/2)/k along its particles'
  /// longest extent. Collective: every rank must call it with the same `parts`.
  static Bisection build(const Vec3* x, const double* work, std::size_t n, int parts,
                         const Reduction& reduce);

  int parts() const { return static_cast<int>(boxes_.size()); }
  /// Cell of each part, by part number.
  const std::vector<Box>& boxes() const { return boxes_; }
  /// The part whose cell holds x.
  int owner(const Vec3& x) const;
  /// Appends to `out` the parts other than `self` whose cells come within `reach` of x: where
  /// a particle at x must be sent as a ghost when contacts reach that far.
  void parts_within(const Vec3& x, double reach, int self, std::vector<int>& out) const;

 private:
  struct Node {
    int dim = -1;       // cut dimension; -1 at a leaf
    double cut = 0.0;   // x[dim] < cut: the left child
    int left = -1, right = -1;
    int part = -1;      // at a leaf
  };
  void collect(int node, const Vec3& x, double reach, int self, std::vector<int>& out) const;

  std::vector<Node> nodes_;
  std::vector<Box> boxes_;
};

/// max/mean of the work per part when the particles go to their owners (1 is perfect): the
/// imbalance the run logs and re-cuts on. Collective, like Bisection::build.
double imbalance(const Bisection& b, const Vec3* x, const double* work, std::size_t n,
                 const Reduction& reduce);

}  // namespace burden::dem::parallel
