#include "dem/app/eta.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace burden::app {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Sub-intervals of the integral of the projected particle count over the remaining time.
constexpr int kProjectionIntervals = 256;
// The two-parameter cost fit needs steps and particle-steps that are not (nearly) proportional:
// below this relative determinant (correlation^2 above 0.99) the per-step constant a is left
// out and the wall time taken as proportional to the particle-steps.
constexpr double kMinRelativeDeterminant = 1e-2;
constexpr double kLongestShown_s = 100.0 * 86400.0;
// The first-in first-out plateau is trusted once particles leave at this fraction of the rate
// they arrive: a few early strays (a particle bouncing out of the domain) would otherwise
// imply a residence time far shorter than the stream's and a plateau already reached.
constexpr double kEstablishedOutflowFraction = 0.5;
// Departures, as a fraction of the particles inserted, that are the stream's head arriving at
// a sink rather than a few strays (the rig loses 1 particle of 290 000 out of the domain).
constexpr double kStreamDepartures = 2e-3;

}  // namespace

EtaEstimator::EtaEstimator(double end_time_s, double expected_inserted, double window_s,
                           bool has_sinks)
    : end_s_(end_time_s), expected_inserted_(expected_inserted), window_s_(window_s),
      has_sinks_(has_sinks) {}

void EtaEstimator::add(const ProgressSample& s) {
  window_.push_back(s);
  while (window_.size() > 2 && s.wall_s - window_.front().wall_s > window_s_) window_.pop_front();
  if (!inserting_seen_ && s.inserted > 0) {
    inserting_seen_ = true;
    first_inserting_ = s;
  }
  inserted_history_.emplace_back(s.sim_s, s.inserted);
  fit_cost();
  fit_flow();
}

EtaHistory EtaEstimator::history() const {
  return {inserting_seen_ ? first_inserting_.sim_s : -1.0, inserted_history_};
}

void EtaEstimator::resume(const EtaHistory& h) {
  inserted_history_ = h.inserted;
  inserting_seen_ = h.first_inserting_s >= 0.0;
  first_inserting_ = {};
  first_inserting_.sim_s = std::max(0.0, h.first_inserting_s);
}

void EtaEstimator::fit_cost() {
  // Least squares of dw = a dn + b dp over consecutive samples (n steps, p particle-steps).
  double snn = 0, snp = 0, spp = 0, snw = 0, spw = 0, sw = 0, sn = 0, sp = 0;
  for (std::size_t k = 1; k < window_.size(); ++k) {
    const double dn = window_[k].steps - window_[k - 1].steps;
    const double dp = window_[k].particle_steps - window_[k - 1].particle_steps;
    const double dw = window_[k].wall_s - window_[k - 1].wall_s;
    snn += dn * dn, snp += dn * dp, spp += dp * dp, snw += dn * dw, spw += dp * dw;
    sw += dw, sn += dn, sp += dp;
  }
  const double det = snn * spp - snp * snp;
  if (det > kMinRelativeDeterminant * snn * spp) {
    const double a = (snw * spp - spw * snp) / det, b = (spw * snn - snw * snp) / det;
    if (a >= 0 && b >= 0) {
      a_ = a, b_ = b;
      return;
    }
  }
  a_ = sp > 0 ? 0.0 : (sn > 0 ? sw / sn : 0.0);
  b_ = sp > 0 ? sw / sp : 0.0;
}

void EtaEstimator::fit_flow() {
  const ProgressSample &front = window_.front(), &back = window_.back();
  const double dsim = back.sim_s - front.sim_s, dsteps = back.steps - front.steps;
  dt_ = dsteps > 0 ? dsim / dsteps : 0.0;
  rate_in_ = dsim > 0 ? std::max(0.0, back.inserted - front.inserted) / dsim : 0.0;
  // The outflow ramps up while the stream reaches the sinks: its rate over the last interval.
  const ProgressSample& before = window_[window_.size() >= 2 ? window_.size() - 2 : 0];
  const double dsim_last = back.sim_s - before.sim_s;
  rate_out_ = dsim_last > 0 ? std::max(0.0, back.deleted - before.deleted) / dsim_last : 0.0;
  residence_s_ = -1.0;
  if (back.deleted <= 0 || inserted_history_.empty()) return;
  if (rate_out_ < kEstablishedOutflowFraction * rate_in_) return;
  // First in, first out: the particles gone are the first `deleted` inserted, so the residence
  // time is how long ago the inserted count passed today's deleted count.
  const auto it = std::lower_bound(
      inserted_history_.begin(), inserted_history_.end(), back.deleted,
      [](const std::pair<double, double>& h, double n) { return h.second < n; });
  double t_passed = first_inserting_.sim_s;
  if (it != inserted_history_.end() && it != inserted_history_.begin()) {
    const auto& [t1, n1] = *it;
    const auto& [t0, n0] = *(it - 1);
    t_passed = n1 > n0 ? t0 + (back.deleted - n0) / (n1 - n0) * (t1 - t0) : t1;
  } else if (it != inserted_history_.end()) {
    t_passed = it->first;
  }
  residence_s_ = std::max(0.0, back.sim_s - t_passed);
}

double EtaEstimator::inserted_at(double t_s) const {
  const ProgressSample& now = window_.back();
  if (t_s >= now.sim_s) {
    double projected = now.inserted + rate_in_ * (t_s - now.sim_s);
    if (expected_inserted_ > 0) projected = std::min(projected, std::max(expected_inserted_, now.inserted));
    return projected;
  }
  const auto it = std::lower_bound(
      inserted_history_.begin(), inserted_history_.end(), t_s,
      [](const std::pair<double, double>& h, double t) { return h.first < t; });
  if (it == inserted_history_.begin()) return it->second;
  if (it == inserted_history_.end()) return now.inserted;
  const auto& [t1, n1] = *it;
  const auto& [t0, n0] = *(it - 1);
  return t1 > t0 ? n0 + (t_s - t0) / (t1 - t0) * (n1 - n0) : n1;
}

double EtaEstimator::filling_for_s() const {
  // A few strays out of the domain do not count as the outflow (kEstablishedOutflowFraction).
  if (!has_sinks_ || !inserting_seen_ || window_.empty() || residence_s_ >= 0) return -1;
  return std::max(0.0, window_.back().sim_s - first_inserting_.sim_s);
}

double EtaEstimator::projected_with(double t_s, double residence_s) const {
  const ProgressSample& now = window_.back();
  const double in_system = now.inserted - now.deleted;
  if (residence_s < 0)  // arrivals at the insertion rate, departures at the recent rate
    return std::max(0.0, in_system + inserted_at(t_s) - now.inserted - rate_out_ * (t_s - now.sim_s));
  // What is in the system at t: inserted during the last residence time.
  const double gone = std::max(now.deleted, inserted_at(t_s - residence_s));
  return std::max(0.0, inserted_at(t_s) - gone);
}

double EtaEstimator::residence_now_s() const {
  if (residence_s_ >= 0) return residence_s_;
  const double waited = filling_for_s();
  if (!(waited > 0)) return -1.0;
  // No outflow yet but there will be one: the residence time is at least `waited`, taken as
  // twice that (see the header) — or as `waited` itself once the stream's head has begun to
  // leave (more than strays).
  const ProgressSample& now = window_.back();
  const bool leaving = now.deleted > kStreamDepartures * now.inserted;
  return (leaving ? 1.0 : 2.0) * waited;
}

double EtaEstimator::projected_particles(double t_s) const {
  if (window_.empty()) return 0.0;
  return projected_with(t_s, residence_now_s());
}

double EtaEstimator::eta_with(double residence_s) const {
  if (window_.size() < 2 || !(dt_ > 0)) return kInf;
  const double t0 = window_.back().sim_s, left = end_s_ - t0;
  if (!(left > 0)) return 0.0;
  double integral = 0.0;  // ∫ N dt over the remaining simulated time, trapezoid rule
  const double h = left / kProjectionIntervals;
  double previous = projected_with(t0, residence_s);
  for (int k = 1; k <= kProjectionIntervals; ++k) {
    const double n = projected_with(t0 + k * h, residence_s);
    integral += 0.5 * (previous + n) * h;
    previous = n;
  }
  return a_ * left / dt_ + b_ * integral / dt_;
}

double EtaEstimator::eta_s() const { return eta_with(residence_now_s()); }

std::optional<std::pair<double, double>> EtaEstimator::eta_range_s() const {
  const double waited = filling_for_s();
  if (!(waited > 0)) return std::nullopt;
  return std::make_pair(eta_with(waited), eta_with(-1.0));
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s > kLongestShown_s) return "more than 100 days";
  // Rounded to the unit shown first, then split: 1559.7 s is "26 min 00 s", not "25 min 60 s".
  const double whole_s = std::round(s);
  if (whole_s < 60) return fmt::format("{:.0f} s", whole_s);
  if (whole_s < 3600)
    return fmt::format("{:.0f} min {:02.0f} s", std::floor(whole_s / 60), std::fmod(whole_s, 60));
  const double whole_min = std::round(s / 60);
  return fmt::format("{:.0f} h {:02.0f} min", std::floor(whole_min / 60), std::fmod(whole_min, 60));
}

}  // namespace burden::app
