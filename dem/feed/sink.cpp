#include "dem/feed/sink.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "dem/feed/mass_flow_feeder.hpp"
#include "dem/simulation/simulation.hpp"

namespace burden::dem {

DeletionSink::DeletionSink(std::string name, Classifier classify, bool keep_records)
    : name_(std::move(name)), classify_(std::move(classify)), keep_records_(keep_records) {}

std::size_t DeletionSink::mark(const ParticleStore& p, double t_s, std::vector<char>& remove) {
  const auto n = static_cast<std::int64_t>(p.size());
  marks_.assign(p.size(), RemovalReason::keep);
  // The classification runs threaded (it is the sink's whole cost: one test per particle);
  // the booking below only visits the few particles it takes out, in index order.
  std::int64_t flagged = 0;
#pragma omp parallel for schedule(static) reduction(+ : flagged) if (n >= 4096)
  for (std::int64_t i = 0; i < n; ++i) {
    if (remove[i]) continue;
    marks_[i] = classify_(p, static_cast<std::size_t>(i));
    if (marks_[i] != RemovalReason::keep) ++flagged;
  }
  if (flagged == 0) return 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const RemovalReason r = marks_[i];
    if (r == RemovalReason::keep) continue;
    remove[i] = 1;
    if (r == RemovalReason::landed) {
      deleted_.add(p.mass[i]);
      ++deleted_count_;
    } else {
      out_of_domain_.add(p.mass[i]);
      ++out_of_domain_count_;
    }
    if (keep_records_)
      records_.push_back({p.id[i], t_s, p.x[i], p.radius[i], p.mass[i], p.v[i], p.alpha[i],
                          p.material[i], r});
  }
  return static_cast<std::size_t>(flagged);
}

std::size_t DeletionSink::apply(ParticleStore& p, double t_s) {
  std::vector<char> remove(p.size(), 0);
  if (mark(p, t_s, remove) == 0) return 0;
  return p.remove_if([&](std::size_t i) { return remove[i] != 0; });
}

void DeletionSink::save_state(StateWriter& w) const {
  w.array(records_);
  deleted_.save(w);
  out_of_domain_.save(w);
  w.pod(static_cast<std::uint64_t>(deleted_count_));
  w.pod(static_cast<std::uint64_t>(out_of_domain_count_));
}

void DeletionSink::load_state(StateReader& r) {
  r.array(records_);
  deleted_.load(r);
  out_of_domain_.load(r);
  deleted_count_ = r.pod<std::uint64_t>();
  out_of_domain_count_ = r.pod<std::uint64_t>();
}

void DeletionSink::merge_state(StateReader& r) {
  std::vector<LandingRecord> records;
  r.array(records);
  records_.insert(records_.end(), records.begin(), records.end());
  CompensatedSum deleted, out_of_domain;
  deleted.load(r);
  out_of_domain.load(r);
  deleted_.add(deleted.value());
  out_of_domain_.add(out_of_domain.value());
  deleted_count_ += r.pod<std::uint64_t>();
  out_of_domain_count_ += r.pod<std::uint64_t>();
}

void DeletionSink::clear_state() {
  records_.clear();
  deleted_ = CompensatedSum();
  out_of_domain_ = CompensatedSum();
  deleted_count_ = out_of_domain_count_ = 0;
}

void DeletionSink::merge_rank_states(const std::vector<std::string>& states, std::size_t first) {
  for (std::size_t k = first; k < states.size(); ++k) {
    StateReader r(states[k], fmt::format("rank {} ({} sink)", k, name_));
    merge_state(r);
  }
  sort_records();
}

void DeletionSink::sort_records() {
  std::stable_sort(records_.begin(), records_.end(), [](const LandingRecord& a, const LandingRecord& b) {
    return a.time_s != b.time_s ? a.time_s < b.time_s : a.id < b.id;
  });
}

void DeletionSink::attach(Simulation& sim) {
  sim.add_sink([this](const ParticleStore& p, double t_s, std::vector<char>& remove) {
    mark(p, t_s, remove);
  });
}

StockLineSinkSettings StockLineSinkSettings::from_toml(const toml::table& t, const TomlContext& c) {
  reject_unknown_keys(t, {"z_stock_line_m", "domain_min_m", "domain_max_m", "keep_records"}, c);
  StockLineSinkSettings s;
  s.z_stock_line_m = require_double(t, "z_stock_line_m", c);
  s.keep_records = get_bool(t, "keep_records", true, c);
  if (t.contains("domain_min_m") != t.contains("domain_max_m"))
    throw_input_error(c, t.contains("domain_min_m") ? "domain_max_m" : "domain_min_m",
                      "both domain_min_m and domain_max_m, or neither", "only one");
  if (t.contains("domain_min_m")) {
    s.has_domain = true;
    s.domain_min_m = require_vec3(t, "domain_min_m", c);
    s.domain_max_m = require_vec3(t, "domain_max_m", c);
    if (!(s.domain_max_m.array() > s.domain_min_m.array()).all())
      throw_input_error(c, "domain_max_m", "a corner above domain_min_m in x, y and z",
                        fmt::format("[{}, {}, {}]", s.domain_max_m.x(), s.domain_max_m.y(),
                                    s.domain_max_m.z()));
  }
  return s;
}

StockLineSink::StockLineSink(const StockLineSinkSettings& s)
    : DeletionSink(
          "stock_line",
          [s](const ParticleStore& p, std::size_t i) {
            const Vec3& x = p.x[i];
            if (x.z() < s.z_stock_line_m) return RemovalReason::landed;
            if (s.has_domain && ((x.array() < s.domain_min_m.array()).any() ||
                                 (x.array() > s.domain_max_m.array()).any()))
              return RemovalReason::out_of_domain;
            return RemovalReason::keep;
          },
          s.keep_records) {}

double MassLedger::in_system_kg(const ParticleStore& p) {
  CompensatedSum m;
  for (double mi : p.mass) m.add(mi);
  return m.value();
}

double MassLedger::imbalance_kg(const ParticleStore& p) const {
  CompensatedSum accounted;
  accounted.add(in_system_kg(p));
  accounted.add(deleted_kg);
  accounted.add(out_of_domain_kg);
  return inserted_kg - accounted.value();
}

MassLedger MassLedger::collect(const MassFlowFeeder& feeder,
                               std::initializer_list<const DeletionSink*> sinks) {
  MassLedger l;
  l.inserted_kg = feeder.inserted_mass_kg();
  for (const DeletionSink* s : sinks) {
    l.deleted_kg += s->deleted_mass_kg();
    l.out_of_domain_kg += s->out_of_domain_mass_kg();
  }
  return l;
}

}  // namespace burden::dem
