#pragma once
// Where a run's wall time goes, stage by stage (the breakdown LIGGGHTS prints as Pair, Neigh,
// Modify, Output, ...): seconds accumulated over the run, read by the performance log and
// printed at the end of `burden run`. Seven clock reads per step: ~0.2 µs against a step of
// milliseconds.
#include <algorithm>
#include <array>
#include <chrono>
#include <string_view>

namespace burden::dem {

enum class Stage : int {
  feed,         // pre-step hooks: insertion
  integrate,    // half kick + drift, wall motion
  neighbor,     // rebuilds (with deletion and re-sort) and in-place appends
  forces,       // contacts (pair and wall), reduction, second half kick
  instruments,  // post-step hooks: sampling
  output,       // snapshots, checkpoints, progress (the caller's)
  comm,         // with MPI ranks: ghost motion, migration, ghost exchange, the rebuild vote
                // (LIGGGHTS' "Comm"; a rank's wait for the others is in it)
  count
};

constexpr std::array<std::string_view, static_cast<int>(Stage::count)> kStageNames{
    "feed", "integrate", "neighbor", "forces", "instruments", "output", "comm"};

class StageTimes {
 public:
  using Clock = std::chrono::steady_clock;
  /// Charges the time since the previous mark (or since start()) to `s`.
  void mark(Stage s) {
    const Clock::time_point now = Clock::now();
    seconds_[static_cast<int>(s)] += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  /// Charges `a_seconds` of the time since the previous mark to `a`, the rest to `b`.
  void mark_split(Stage a, double a_seconds, Stage b) {
    const Clock::time_point now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    const double to_a = std::clamp(a_seconds, 0.0, since);
    seconds_[static_cast<int>(a)] += to_a;
    seconds_[static_cast<int>(b)] += since - to_a;
    last_ = now;
  }
  /// Moves `seconds` already charged to `from` to `to` (a part of a stage measured inside it).
  void move(Stage from, Stage to, double seconds) {
    const double moved = std::clamp(seconds, 0.0, seconds_[static_cast<int>(from)]);
    seconds_[static_cast<int>(from)] -= moved;
    seconds_[static_cast<int>(to)] += moved;
  }
  /// Starts a new interval without charging the time before it.
  void start() { last_ = Clock::now(); }
  double seconds(Stage s) const { return seconds_[static_cast<int>(s)]; }
  /// A restart goes on from the stopped run's figures.
  void set_seconds(Stage s, double v) { seconds_[static_cast<int>(s)] = v; }

 private:
  std::array<double, static_cast<int>(Stage::count)> seconds_{};
  Clock::time_point last_ = Clock::now();
};

}  // namespace burden::dem
