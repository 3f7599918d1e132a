#pragma once
// Random numbers for the feed, reproducible across compilers and standard libraries.
//
// Why not std::uniform_real_distribution / std::normal_distribution: the standard fixes the
// output sequence of std::mt19937_64 exactly, but it does not fix the algorithms of the
// distributions; libstdc++, libc++ and MSVC turn the same engine output into different
// numbers. A case run with the same seed must give the same particles (same sizes, same α)
// everywhere, so the gas-on and gas-off runs and the peers' runs stay comparable. Hence the
// engine from the standard and the transforms written here.
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>

#include "dem/core/state_stream.hpp"
#include "dem/core/types.hpp"

namespace burden::dem {

class FeedRng {
 public:
  explicit FeedRng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform on [0, 1): the top 53 bits of one engine draw, scaled by 2^-53.
  double uniform01() {
    constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
    return static_cast<double>(engine_() >> 11) * kTwoToMinus53;
  }
  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  /// Standard normal by the Box-Muller transform (one value per call, two engine draws:
  /// nothing cached, so a draw never depends on the parity of earlier calls).
  double standard_normal() {
    const double u1 = 1.0 - uniform01();  // (0, 1]: log is finite
    const double u2 = uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

  /// The engine's state in the standard's text form (exact; checkpoints).
  void save(StateWriter& w) const {
    std::ostringstream s;
    s << engine_;
    w.text(s.str());
  }
  void load(StateReader& r) {
    std::istringstream s(r.text());
    s >> engine_;
    if (!s) throw InputError("corrupt checkpoint (random-generator state)");
  }

 private:
  std::mt19937_64 engine_;
};

/// Neumaier's compensated sum: the mass ledger adds ~10^6 particle masses and must balance to
/// round-off, independent of the order of the additions.
class CompensatedSum {
 public:
  void add(double x) {
    const double t = sum_ + x;
    if (std::abs(sum_) >= std::abs(x))
      compensation_ += (sum_ - t) + x;
    else
      compensation_ += (x - t) + sum_;
    sum_ = t;
  }
  double value() const { return sum_ + compensation_; }
  void save(StateWriter& w) const {
    w.pod(sum_);
    w.pod(compensation_);
  }
  void load(StateReader& r) {
    r.pod(sum_);
    r.pod(compensation_);
  }

 private:
  double sum_ = 0.0;
  double compensation_ = 0.0;
};

}  // namespace burden::dem
