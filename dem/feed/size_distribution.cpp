#include "dem/feed/size_distribution.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace burden::dem {

namespace {

constexpr double kMetresPerMillimetre = 1e-3;
// Burden particles (sinter, pellets, coke, the fines in Table 2) are millimetres to centimetres;
// a diameter below 1 mm is far more often a value in metres typed into a *_mm key, which
// multiplies the particle count by 1e9 per factor 1e3.
constexpr double kSmallestPlausibleDiameter_mm = 1.0;
// Slack for the decimal round-off of a sum such as 0.142*3 + 0.115*5 = 1.001 exactly on paper.
constexpr double kSumRoundOff = 1e-12;
// Particle counts of a report's size table (Table 1: ~2e5 per class); 2^53 ~ 9e15 is where a
// double stops holding whole numbers exactly.
constexpr double kMaxCountInReport = 1e15;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  std::size_t used = 0;
  try {
    out = std::stod(s, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == s.size() && std::isfinite(out);
}

/// The warning of a probable unit mistake; the particle-count check before step 0 refuses the
/// case when the count it implies cannot fit the machine.
void warn_below_one_millimetre(const std::string& source, const std::vector<double>& d_mm) {
  static std::set<std::string> warned;  // the feed's sizes are read more than once
  for (double d : d_mm)
    if (d > 0 && d < kSmallestPlausibleDiameter_mm && warned.insert(source).second) {
      spdlog::warn("{}: a diameter of {:g} mm is below {:g} mm — did you mean metres? (the "
                   "values are millimetres: 15 mm is 15.0, not 0.015)",
                   source, d, kSmallestPlausibleDiameter_mm);
      return;
    }
}

}  // namespace

SizeDistribution::SizeDistribution(std::vector<double> diameters_m,
                                   std::vector<double> mass_fractions, const std::string& source,
                                   std::vector<long long> counts_in_report)
    : source_(source) {
  if (diameters_m.empty())
    throw InputError(fmt::format("{}: expected at least one size class, found none", source));
  if (diameters_m.size() != mass_fractions.size())
    throw InputError(fmt::format("{}: expected as many mass fractions as diameters, found {} and {}",
                                 source, mass_fractions.size(), diameters_m.size()));
  if (counts_in_report.empty()) counts_in_report.assign(diameters_m.size(), -1);
  assert(counts_in_report.size() == diameters_m.size());
  for (std::size_t k = 0; k < diameters_m.size(); ++k) {
    if (!(diameters_m[k] > 0.0))
      throw InputError(fmt::format("{}: size class {}: expected a diameter > 0, found {} m", source,
                                   k + 1, diameters_m[k]));
    if (!(mass_fractions[k] >= 0.0))
      throw InputError(fmt::format("{}: size class {}: expected a mass fraction >= 0, found {}",
                                   source, k + 1, mass_fractions[k]));
  }
  std::vector<std::size_t> order(diameters_m.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return diameters_m[a] < diameters_m[b]; });
  given_sum_ = 0.0;
  for (std::size_t k : order) {
    if (!diameter_m_.empty() && diameter_m_.back() == diameters_m[k])
      throw InputError(fmt::format("{}: expected distinct diameters, found {} m twice", source,
                                   diameters_m[k]));
    diameter_m_.push_back(diameters_m[k]);
    mass_fraction_.push_back(mass_fractions[k]);
    count_.push_back(counts_in_report[k]);
    given_sum_ += mass_fractions[k];
  }
  if (!(std::abs(given_sum_ - 1.0) <= kFractionSumTolerance + kSumRoundOff))
    throw InputError(fmt::format("{}: expected mass fractions summing to 1 (within {}), found {}",
                                 source, kFractionSumTolerance, given_sum_));
  if (given_sum_ != 1.0) {
    // Say so when the table itself was off, not for the round-off of a computed blend.
    if (std::abs(given_sum_ - 1.0) > kSumRoundOff)
      spdlog::info("{}: mass fractions sum to {:.6f}; normalised to 1", source, given_sum_);
    for (double& w : mass_fraction_) w /= given_sum_;
  }
  // Number probability from mass fractions: a class of mass fraction w_k and particle mass
  // ∝ d_k^3 contributes w_k / d_k^3 particles per unit mass.
  double total = 0.0;
  for (std::size_t k = 0; k < size(); ++k) {
    number_fraction_.push_back(mass_fraction_[k] / std::pow(diameter_m_[k], 3));
    total += number_fraction_.back();
  }
  if (!(total > 0.0))
    throw InputError(fmt::format("{}: expected at least one mass fraction > 0, found all zero",
                                 source));
  double cumulative = 0.0;
  for (double& p : number_fraction_) {
    p /= total;
    cumulative += p;
    number_cdf_.push_back(cumulative);
  }
  number_cdf_.back() = 1.0;
}

std::size_t SizeDistribution::class_for(double u) const {
  const auto it = std::upper_bound(number_cdf_.begin(), number_cdf_.end(), u);
  return std::min<std::size_t>(it - number_cdf_.begin(), size() - 1);
}

double SizeDistribution::mean_particle_mass_kg(double density_kg_per_m3) const {
  double m = 0.0;
  for (std::size_t k = 0; k < size(); ++k)
    m += number_fraction_[k] * density_kg_per_m3 * kPi / 6.0 * std::pow(diameter_m_[k], 3);
  return m;
}

SizeDistribution SizeDistribution::from_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw InputError(fmt::format("{}: size-distribution file not found or not readable", path));
  std::string line;
  int line_no = 0;
  int col_d = -1, col_w = -1, col_n = -1;
  std::size_t n_cols = 0;
  std::vector<double> d, w;
  std::vector<long long> n;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    const auto cells = split_csv(s);
    if (col_d < 0) {  // the header
      for (std::size_t k = 0; k < cells.size(); ++k) {
        if (cells[k] == "diameter_mm") col_d = static_cast<int>(k);
        if (cells[k] == "mass_fraction") col_w = static_cast<int>(k);
        if (cells[k] == "count_in_report") col_n = static_cast<int>(k);
      }
      if (col_d < 0 || col_w < 0)
        throw InputError(fmt::format(
            "{}:{}: expected a header with columns diameter_mm,mass_fraction[,count_in_report], "
            "found '{}'", path, line_no, s));
      n_cols = cells.size();
      continue;
    }
    if (cells.size() != n_cols)
      throw InputError(fmt::format("{}:{}: expected {} columns, found {}", path, line_no, n_cols,
                                   cells.size()));
    double dv = 0, wv = 0, nv = -1;
    if (!parse_number(cells[col_d], dv) || !(dv > 0))
      throw InputError(fmt::format("{}:{}: column diameter_mm: expected a number > 0, found '{}'",
                                   path, line_no, cells[col_d]));
    if (!parse_number(cells[col_w], wv) || !(wv >= 0))
      throw InputError(fmt::format(
          "{}:{}: column mass_fraction: expected a number >= 0, found '{}'", path, line_no,
          cells[col_w]));
    // The bound keeps the count exact in a double and representable as long long (1e300
    // passed as a whole number, and its conversion was undefined behaviour).
    if (col_n >= 0 && !cells[col_n].empty() &&
        (!parse_number(cells[col_n], nv) || nv < 0 || nv > kMaxCountInReport ||
         nv != std::floor(nv)))
      throw InputError(fmt::format(
          "{}:{}: column count_in_report: expected a whole number in [0, {:g}] or nothing, "
          "found '{}'", path, line_no, kMaxCountInReport, cells[col_n]));
    d.push_back(dv);
    w.push_back(wv);
    n.push_back(static_cast<long long>(nv));
  }
  if (col_d < 0)
    throw InputError(fmt::format("{}: expected a header line and size classes, found nothing",
                                 path));
  warn_below_one_millimetre(path, d);
  for (double& x : d) x *= kMetresPerMillimetre;
  return SizeDistribution(std::move(d), std::move(w), path, std::move(n));
}

SizeDistribution SizeDistribution::from_toml(const toml::table& t, const TomlContext& c) {
  reject_unknown_keys(t, {"file", "diameters_mm", "mass_fractions"}, c);
  const bool has_file = t.contains("file");
  const bool has_inline = t.contains("diameters_mm") || t.contains("mass_fractions");
  if (has_file == has_inline)
    throw_input_error(c, "file", "either 'file' or 'diameters_mm' with 'mass_fractions'",
                      has_file ? "both" : "neither");
  if (has_file) {
    std::filesystem::path p = require_string(t, "file", c);
    if (p.is_relative()) p = std::filesystem::path(c.file).parent_path() / p;
    // A regular file only: a folder reads as empty, /dev/zero or a FIFO would never end.
    if (!std::filesystem::is_regular_file(p))
      throw_input_error(c, "file", "an existing size-distribution CSV file",
                        fmt::format("'{}' ({})", p.string(),
                                    std::filesystem::exists(p) ? "not a regular file"
                                                               : "not found"));
    return from_csv(p.string());
  }
  std::vector<double> d = get_doubles(t, "diameters_mm", c);
  const std::vector<double> w = get_doubles(t, "mass_fractions", c);
  warn_below_one_millimetre(c.where("diameters_mm"), d);
  for (double& x : d) x *= kMetresPerMillimetre;
  return SizeDistribution(std::move(d), w, c.where("diameters_mm/mass_fractions"));
}

SizeSchedule::SizeSchedule(SizeDistribution constant) { knots_.emplace_back(0.0, std::move(constant)); }

SizeSchedule::SizeSchedule(std::vector<std::pair<double, SizeDistribution>> knots,
                           const std::string& source)
    : knots_(std::move(knots)) {
  if (knots_.empty())
    throw InputError(fmt::format("{}: expected at least one distribution, found none", source));
  for (std::size_t i = 0; i < knots_.size(); ++i) {
    if (knots_[i].second.empty())
      throw InputError(fmt::format("{}: entry {} has an empty distribution", source, i + 1));
    if (i > 0 && !(knots_[i].first > knots_[i - 1].first))
      throw InputError(fmt::format("{}: entry {}: expected time_s > {} (strictly increasing), "
                                   "found {}", source, i + 1, knots_[i - 1].first, knots_[i].first));
  }
}

SizeSchedule SizeSchedule::blend(SizeDistribution fines_first, SizeDistribution coarse_later,
                                 double t_begin_s, double t_end_s) {
  std::vector<std::pair<double, SizeDistribution>> k;
  k.emplace_back(t_begin_s, std::move(fines_first));
  k.emplace_back(t_end_s, std::move(coarse_later));
  return SizeSchedule(std::move(k), "size blend");
}

SizeSchedule SizeSchedule::from_toml(const toml::table& feed, const TomlContext& c) {
  const bool has_const = feed.contains("sizes");
  const bool has_schedule = feed.contains("size_schedule");
  if (has_const == has_schedule)
    throw_input_error(c, "sizes", "either a table [sizes] or entries [[size_schedule]]",
                      has_const ? "both" : "neither");
  if (has_const) return SizeSchedule(SizeDistribution::from_toml(require_table(feed, "sizes", c),
                                                                 c.child("sizes")));
  std::vector<std::pair<double, SizeDistribution>> knots;
  const auto entries = get_table_array(feed, "size_schedule", c);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const TomlContext ci = c.child(fmt::format("size_schedule[{}]", i));
    toml::table rest = *entries[i];
    const double t = require_double(rest, "time_s", ci);
    rest.erase("time_s");
    knots.emplace_back(t, SizeDistribution::from_toml(rest, ci));
  }
  return SizeSchedule(std::move(knots), c.where("size_schedule"));
}

std::pair<std::size_t, double> SizeSchedule::blend_weight(double t_s) const {
  assert(!knots_.empty());
  if (knots_.size() == 1 || t_s <= knots_.front().first) return {0, 0.0};
  if (t_s >= knots_.back().first) return {knots_.size() - 2, 1.0};
  std::size_t i = 0;
  while (t_s >= knots_[i + 1].first) ++i;
  const double w = (t_s - knots_[i].first) / (knots_[i + 1].first - knots_[i].first);
  return {i, w};
}

SizeDistribution SizeSchedule::at(double t_s) const {
  const auto [i, w] = blend_weight(t_s);
  if (knots_.size() == 1 || w == 0.0) return knots_[i].second;
  if (w == 1.0) return knots_[i + 1].second;
  std::map<double, double> fractions;  // diameter -> blended mass fraction
  for (const auto& [dist, weight] : {std::pair{&knots_[i].second, 1.0 - w},
                                     std::pair{&knots_[i + 1].second, w}})
    for (std::size_t k = 0; k < dist->size(); ++k)
      fractions[dist->diameter_m(k)] += weight * dist->mass_fraction(k);
  std::vector<double> d, f;
  for (const auto& [dk, fk] : fractions) {
    d.push_back(dk);
    f.push_back(fk);
  }
  return SizeDistribution(std::move(d), std::move(f), fmt::format("size blend at t = {} s", t_s));
}

double SizeSchedule::min_diameter_m() const {
  double d = knots_.at(0).second.min_diameter_m();
  for (const auto& k : knots_) d = std::min(d, k.second.min_diameter_m());
  return d;
}

double SizeSchedule::max_diameter_m() const {
  double d = knots_.at(0).second.max_diameter_m();
  for (const auto& k : knots_) d = std::max(d, k.second.max_diameter_m());
  return d;
}

}  // namespace burden::dem
