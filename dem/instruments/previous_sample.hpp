#pragma once
// What an instrument keeps of each particle from one sample to the next (where it was at the
// last sample, to find where it crossed a plane or hit a rod in between), by particle id.
//
// A dense array over the ids from the smallest in the store to the largest: ids are handed out
// in increasing order and a charging stream leaves about first in, first out, so the range
// stays within a small factor of the particles in the system. A lookup is an index; the hash
// map this replaces cost two hash operations and a node allocation per particle, instrument and
// sample (7-10 ns per particle-step of the rig's ~110, serial; docs/performance.md).
#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "dem/core/state_stream.hpp"
#include "dem/core/types.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

/// How many samples an instrument took and when the first and the last were (the interval a
/// crossing between two samples is placed in; the CSVs' time folder).
struct SampleSpan {
  std::size_t count = 0;
  double first_s = 0.0;
  double last_s = 0.0;
  /// After a sample at simulated time t_s.
  void advance(double t_s) {
    if (count == 0) first_s = t_s;
    last_s = t_s;
    ++count;
  }
  void save(StateWriter& w) const {
    w.pod(static_cast<std::uint64_t>(count));
    w.pod(first_s);
    w.pod(last_s);
  }
  void load(StateReader& r) {
    count = r.pod<std::uint64_t>();
    r.pod(first_s);
    r.pod(last_s);
  }
};

template <class T>
class PreviousSample {
 public:
  /// Starts a sample of `p`: what store() wrote during the last sample is what previous()
  /// reads now; anything older is gone.
  void begin(const ParticleStore& p) {
    ++sample_;
    if (p.empty()) return;
    const auto [lo, hi] = std::minmax_element(p.id.begin(), p.id.end());
    if (value_.empty()) base_ = *lo;
    if (*lo < base_) {  // after a restart, a particle older than every saved entry
      const std::size_t grow = base_ - *lo;
      value_.insert(value_.begin(), grow, value_.front());  // filler: stamp 0 marks it unused
      stamp_.insert(stamp_.begin(), grow, 0);
      base_ = *lo;
    }
    // Ids below the store's smallest belong to particles gone for good: drop them once they
    // are half the array (amortised: each entry is moved at most once per halving).
    const std::size_t dead = *lo - base_;
    if (dead > 1024 && 2 * dead > value_.size()) {
      value_.erase(value_.begin(), value_.begin() + static_cast<std::ptrdiff_t>(dead));
      stamp_.erase(stamp_.begin(), stamp_.begin() + static_cast<std::ptrdiff_t>(dead));
      base_ = *lo;
    }
    const std::size_t needed = *hi - base_ + 1;
    if (needed > value_.size()) {
      value_.resize(needed);
      stamp_.resize(needed, 0);
    }
  }
  /// The state stored for the particle at the last sample, or nullptr. Valid until store()
  /// writes the same particle.
  const T* previous(ParticleId id) const {
    const std::size_t k = id - base_;  // wraps for id < base_: then out of range
    return k < value_.size() && stamp_[k] == sample_ - 1 ? &value_[k] : nullptr;
  }
  /// Stores the particle's state for the next sample (the particle must be in the store that
  /// begin() was given).
  void store(ParticleId id, const T& v) {
    const std::size_t k = id - base_;
    value_[k] = v;
    stamp_[k] = sample_;
  }

  /// Checkpoint: the entries of the last sample, as an id-sorted map (StateWriter::map's bytes).
  void save(StateWriter& w) const {
    std::uint64_t n = 0;
    for (std::uint32_t s : stamp_) n += s == sample_;
    w.pod(n);
    for (std::size_t k = 0; k < value_.size(); ++k)
      if (stamp_[k] == sample_) {
        w.pod(static_cast<ParticleId>(base_ + k));
        w.pod(value_[k]);
      }
  }
  void load(StateReader& r) {
    std::map<ParticleId, T> m;
    r.map(m);
    value_.clear();
    stamp_.clear();
    sample_ = kFirstSample;  // the loaded entries are the last sample's
    base_ = m.empty() ? 0 : m.begin()->first;
    if (m.empty()) return;
    value_.resize(m.rbegin()->first - base_ + 1);
    stamp_.assign(value_.size(), 0);
    for (const auto& [id, v] : m) {
      value_[id - base_] = v;
      stamp_[id - base_] = sample_;
    }
  }
  std::size_t bytes() const {
    return value_.capacity() * sizeof(T) + stamp_.capacity() * sizeof(std::uint32_t);
  }

 private:
  std::vector<T> value_;
  // Samples are numbered from kFirstSample; stamp 0 (never stored) matches no sample's
  // predecessor, and neither does the number before the first sample.
  static constexpr std::uint32_t kFirstSample = 2;
  std::vector<std::uint32_t> stamp_;       // the sample that stored the entry (0: none)
  ParticleId base_ = 0;                    // the id of value_[0]
  std::uint32_t sample_ = kFirstSample - 1;  // the sample under way (or the last, between)
};

}  // namespace burden::dem
