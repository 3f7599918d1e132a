#include "dem/charging/charging_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <vector>

#include "dem/charging/instrument_reach.hpp"
#include "dem/core/state_stream.hpp"
#include "dem/instruments/csv_output.hpp"
#include "dem/instruments/instruments_summary.hpp"
#include "dem/instruments/outlet_feed_balance.hpp"
#include "dem/parallel/particle_packing.hpp"
#include "dem/simulation/domain.hpp"

namespace burden::dem {

namespace {

constexpr double kRadToDeg = 180.0 / kPi;
// Folder of the stock-line records under postProcessing/burden/ (a rod may not take it).
constexpr const char* kStockLineFolder = "stockLine";

const char* reason_name(RemovalReason r) {
  switch (r) {
    case RemovalReason::landed:
      return "landed";
    case RemovalReason::out_of_domain:
      return "out_of_domain";
    case RemovalReason::keep:
      break;
  }
  return "kept";
}

// Where a particle that has not passed the outlet still counts as in the chute (the feed
// balance, outlet_feed_balance.hpp): the trough from its back wall to the outlet, a largest
// diameter of margin around it, and the feeder's column down to the trough's bottom offset
// below the pivot (the fall onto the chute).
ChuteEnvelope chute_envelope(const FurnaceGeometry& g, double d_max) {
  ChuteEnvelope e;
  const double head = g.chute.head.closed ? g.chute.head.length_m : 0.0;
  e.along_min_m = -(g.chute.length_m + head) - d_max;
  e.lateral_half_width_m = 0.5 * g.chute_inner_width_m() + d_max;
  e.normal_min_m = -d_max;
  e.feed_column_radius_m = 0.5 * g.feeder.inner_diameter_m + d_max;
  e.feed_column_z_min_m = g.chute.pivot_height_m - g.chute.bottom_offset_m;
  return e;
}

// Fewer particles than this are sampled on one thread (starting threads would cost more).
constexpr std::size_t kMinParticlesForThreadedSampling = 4096;

/// Runs the tasks, several at once when `threaded` (a dynamic schedule: their costs differ);
/// an exception a task throws is rethrown here, after all have run.
void run_side_by_side(const std::vector<std::function<void()>>& tasks, bool threaded) {
  std::exception_ptr failure;
  const auto count = static_cast<std::int64_t>(tasks.size());
#pragma omp parallel for schedule(dynamic, 1) if (threaded)
  for (std::int64_t k = 0; k < count; ++k) {
    try {
      tasks[k]();
    } catch (...) {
#pragma omp critical(burden_side_by_side)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

std::unique_ptr<ChargingRun> ChargingRun::attach(const ChargingSettings& settings,
                                                 const CaseFile& cf, Simulation& sim) {
  std::unique_ptr<ChargingRun> run(new ChargingRun(settings, cf, sim));
  run->add_walls();
  ChargingRun* self = run.get();
  self->feeder_.attach(sim);
  // The stock-line sink runs where the neighbor lists are rebuilt (Simulation::add_sink): the
  // deletion is folded into the rebuild's re-sort, so the thousands of landings per second
  // never force a rebuild of their own. The instruments sample every sample_interval_s.
  self->sink_.attach(sim);
  sim.add_post_step(
      [self](Simulation& s) {
        const double half_step = 0.5 * s.time_step();
        if (s.time() + half_step >= self->next_sample_s_) {
          self->sample(s);
          while (self->next_sample_s_ <= s.time() + half_step)
            self->next_sample_s_ += self->settings_.sample_interval_s;
        }
      },
      [self](const Simulation& s) { return s.steps_to_reach(self->next_sample_s_); });
  return run;
}

ChargingRun::ChargingRun(const ChargingSettings& settings, const CaseFile& cf, Simulation& sim)
    : settings_(settings),
      kinematics_(settings.kinematics()),
      sim_(sim),
      feeder_(settings.feeder),
      sink_(settings.sink),
      piv_(settings.piv),
      flow_width_(settings.flow_width),
      mass_flow_(settings.mass_flow),
      end_time_s_(settings.end_time_s()),
      estimated_particles_(settings.estimated_particles()),
      next_sample_s_(sim.time()) {
  // The Simulation's materials must be the case's: the wall indices were resolved there.
  if (sim.materials().size() != cf.materials.size())
    throw InputError(
        fmt::format("{}: the simulation's material table is not the case's ({} "
                    "materials, the case has {})",
                    cf.file.string(), sim.materials().size(), cf.materials.size()));
  for (const RodSpec& r : settings.rods) rods_.emplace_back(r.rod);
  if (!settings.trajectory.planes.empty())
    trajectory_ = std::make_unique<TrajectoryBand>(settings.trajectory);
}

void ChargingRun::add_walls() {
  const FurnaceGeometry& g = settings_.furnace;
  WallSet& walls = sim_.walls();
  display_ = {g.chute_mesh(), g.feeder_mesh(), g.throat_mesh()};
  first_wall_ =
      walls.add_mesh(display_[0], settings_.liner_material, kinematics_.wall_motion(), "chute");
  walls.add_mesh(display_[1], settings_.feeder_material, WallMotion::fixed(), "feeder");
  walls.add_cylinder(g.throat_wall(), settings_.throat_material, WallMotion::fixed(), "throat");
  walls.update(sim_.time());
}

void ChargingRun::sample(Simulation& sim) {
  const double t = sim.time();
  // On MPI ranks the instruments live on rank 0 (they follow particles by id from sample to
  // sample, and a particle changes ranks), which gathers every rank's particles within their
  // reach (InstrumentReach), with each rank's count of particles.
  Domain* domain = sim.domain();
  std::uint64_t in_system = sim.particles().size();
  if (domain) {
    const ParticleStore& own = sim.particles();
    std::vector<double> fastest{0.0, 0.0};
    for (std::size_t i = 0; i < own.size(); ++i) {
      fastest[0] = std::max(fastest[0], own.v[i].squaredNorm());
      fastest[1] = std::max(fastest[1], own.radius[i]);
    }
    domain->max(fastest);
    const InstrumentReach reach(settings_, rods_, kinematics_, t, settings_.sample_interval_s,
                                std::sqrt(fastest[0]), fastest[1],
                                sim.settings().gravity_m_per_s2.norm());
    std::vector<Index> near;
    for (std::size_t i = 0; i < own.size(); ++i)
      if (reach(own.x[i])) near.push_back(static_cast<Index>(i));
    StateWriter w;
    w.pod(static_cast<std::uint64_t>(own.size()));
    w.text(parallel::pack_particles(own, near));
    const std::vector<std::string> got = domain->gather_to_root(w.release());
    if (!domain->root()) {
      ++samples_;
      return;
    }
    std::vector<std::string> parts;
    in_system = 0;
    for (std::size_t k = 0; k < got.size(); ++k) {
      StateReader r(got[k], fmt::format("rank {} (instruments)", k));
      in_system += r.pod<std::uint64_t>();
      parts.push_back(r.text());
    }
    sampled_ = parallel::unpack_in_id_order(parts, own.coupled(), "instruments");
  }
  const ParticleStore& p = domain ? sampled_ : sim.particles();
  const ChuteFrame frame = kinematics_.frame(t);
  // Each instrument keeps its own state and only reads the store: they sample side by side,
  // one per thread at a time (serial, they were 4 % of the full rig's wall time with the
  // second core idle). What each records does not depend on the order they run in.
  std::vector<std::function<void()>> instruments = {
      [&] { piv_.sample(p, t, frame); }, [&] { flow_width_.sample(p, t, frame); },
      [&] { mass_flow_.sample(p, t, frame); }};
  for (MeteringRod& rod : rods_) instruments.push_back([&rod, &p, t] { rod.sample(p, t); });
  if (trajectory_) instruments.push_back([&] { trajectory_->sample(p, t); });
  run_side_by_side(instruments, p.size() >= kMinParticlesForThreadedSampling);
  ++samples_;
  particles_sampled_ += in_system;
}

void ChargingRun::gather_for_outputs(bool with_particles) const {
  Domain* domain = sim_.domain();
  if (!domain) return;
  StateWriter w;
  sink_.save_state(w);
  gathered_sink_ = std::make_unique<StockLineSink>(settings_.sink);
  gathered_sink_->merge_rank_states(domain->gather_to_root(w.release()), 0);
  if (!with_particles) return;
  gathered_particles_ = parallel::unpack_in_id_order(
      domain->gather_to_root(parallel::pack_all_particles(sim_.particles())),
      sim_.particles().coupled(), "outputs");
}

const DeletionSink& ChargingRun::output_sink() const {
  return gathered_sink_ ? *gathered_sink_ : sink_;
}

const ParticleStore& ChargingRun::output_particles() const {
  return sim_.domain() ? gathered_particles_ : sim_.particles();
}

FeedBalance ChargingRun::feed_balance() const {
  const DeletionSink& sink = output_sink();
  std::vector<RemovedParticle> removed;
  removed.reserve(sink.records().size());
  for (const LandingRecord& r : sink.records()) removed.push_back({r.id, r.mass_kg});
  return dem::feed_balance(
      removed, output_particles(), mass_flow_, kinematics_.frame(sim_.time()),
      chute_envelope(settings_.furnace, settings_.feeder.sizes.max_diameter_m()));
}

MassLedger ChargingRun::ledger() const { return MassLedger::collect(feeder_, {&output_sink()}); }

double ChargingRun::imbalance_kg() const { return ledger().imbalance_kg(output_particles()); }

LandingDistribution ChargingRun::landing() const {
  LandingDistribution d(settings_.landing);
  const double z_s = settings_.sink.z_stock_line_m;
  for (const LandingRecord& r : output_sink().records()) {
    if (r.reason != RemovalReason::landed) continue;
    // The sink removes a particle at the first neighbor-list rebuild after its centre passed
    // the stock line (every ~10-50 steps): move it back along its velocity to the crossing
    // (gravity's curvature over those few steps is below a micrometre).
    const double vz = r.velocity_m_per_s.z();
    const double back_s = vz < 0.0 ? (z_s - r.position_m.z()) / vz : 0.0;  // <= 0
    d.add(Landing{r.time_s + back_s, r.position_m + back_s * r.velocity_m_per_s, r.radius_m,
                  r.mass_kg, r.velocity_m_per_s});
  }
  return d;
}

nlohmann::json ChargingRun::summary() const {
  gather_for_outputs();
  return summary_of_outputs();
}

nlohmann::json ChargingRun::summary_of_outputs() const {
  using nlohmann::json;
  const MassLedger l = ledger();
  const ParticleStore& p = output_particles();
  const DeletionSink& sink = output_sink();
  json j = json::object();
  j["mass_kg"] = {{"inserted", l.inserted_kg},
                  {"in_system", MassLedger::in_system_kg(p)},
                  {"deleted", l.deleted_kg},
                  {"out_of_domain", l.out_of_domain_kg},
                  {"imbalance", l.imbalance_kg(p)}};
  j["particles"] = {{"inserted", feeder_.inserted_count()},
                    {"deleted", sink.deleted_count()},
                    {"out_of_domain", sink.out_of_domain_count()},
                    {"in_system", p.size()}};
  j["outlet"] = outlet_summary(&piv_, &flow_width_, &mass_flow_);
  j["outlet"].update(feed_balance().summary());
  j["rods"] = rods_summary(rods_);
  j["trajectory"] = trajectory_ ? trajectory_->summary() : json(nullptr);
  j["landing"] = landing().summary();
  j["feed"] = {{"mass_flow_kg_per_s", settings_.feeder.mass_flow_kg_per_s},
               {"target_mass_kg", feeder_.target_mass_kg(sim_.time())},
               {"deficit_kg", feeder_.deficit_kg()},
               {"max_deficit_kg", feeder_.max_deficit_kg()},
               {"failed_placements", feeder_.failed_placements()},
               {"entry_speed_m_per_s",
                feeder_.entry_speed_m_per_s(sim_.settings().gravity_m_per_s2.norm())}};
  json tilts = json::array(), rotations = json::array();
  for (const ChargingStep& step : settings_.motion.matrix) {
    tilts.push_back(step.tilt_angle_deg);
    rotations.push_back(step.rotations);
  }
  j["charging"] = {{"tilt_angle_deg", tilts},
                   {"rotations", rotations},
                   {"rotation_speed_rpm", settings_.motion.rotation_speed_rpm},
                   {"rotation_period_s", kinematics_.rotation_period_s()},
                   {"mass_flow_kg_per_s", settings_.feeder.mass_flow_kg_per_s},
                   {"end_time_s", end_time_s_},
                   {"camera_azimuth_deg", settings_.piv.gate.centre_rad * kRadToDeg},
                   {"instrument_samples", samples_},
                   // Σ over the samples of the particles in the system (every rank's; on
                   // ranks the instruments read those within their reach, InstrumentReach).
                   {"instrument_particle_samples", particles_sampled_},
                   {"sample_interval_s", settings_.sample_interval_s}};
  return j;
}

nlohmann::json ChargingRun::finish(const std::filesystem::path& case_dir) {
  sim_.flush_sinks();  // particles past the stock line since the last rebuild
  // On MPI ranks rank 0 holds the instruments and writes; every rank gathers (collective).
  gather_for_outputs();
  if (sim_.domain() && !sim_.domain()->root()) return summary_of_outputs();
  piv_.write_csv(case_dir);
  flow_width_.write_csv(case_dir);
  mass_flow_.write_csv(case_dir);
  for (const MeteringRod& rod : rods_) rod.write_csv(case_dir);
  if (trajectory_) trajectory_->write_csv(case_dir);
  landing().write_csv(case_dir);

  const auto& records = output_sink().records();
  const double t0 = records.empty() ? sim_.time() : records.front().time_s;
  auto out = open_csv(instrument_output_dir(case_dir, kStockLineFolder, t0), "records.csv",
                      "time_s,id,reason,x_m,y_m,z_m,radius_m,mass_kg,vx_m_per_s,vy_m_per_s,"
                      "vz_m_per_s,rolling_friction,material");
  for (const LandingRecord& r : records)
    out << csv_number(r.time_s) << ',' << r.id << ',' << reason_name(r.reason) << ','
        << csv_number(r.position_m.x()) << ',' << csv_number(r.position_m.y()) << ','
        << csv_number(r.position_m.z()) << ',' << csv_number(r.radius_m) << ','
        << csv_number(r.mass_kg) << ',' << csv_number(r.velocity_m_per_s.x()) << ','
        << csv_number(r.velocity_m_per_s.y()) << ',' << csv_number(r.velocity_m_per_s.z()) << ','
        << csv_number(r.rolling_friction) << ',' << r.material << '\n';
  return summary_of_outputs();
}

void ChargingRun::save_state(StateWriter& w) const {
  feeder_.save_state(w);
  // On MPI ranks every rank's sink, merged on rank 0 (collective), which writes the file.
  gather_for_outputs(false);
  output_sink().save_state(w);
  piv_.save_state(w);
  flow_width_.save_state(w);
  mass_flow_.save_state(w);
  w.pod(static_cast<std::uint64_t>(rods_.size()));
  for (const MeteringRod& rod : rods_) rod.save_state(w);
  w.pod(static_cast<std::uint8_t>(trajectory_ != nullptr));
  if (trajectory_) trajectory_->save_state(w);
  w.pod(next_sample_s_);
  w.pod(static_cast<std::uint64_t>(samples_));
}

void ChargingRun::load_state(StateReader& r) {
  feeder_.load_state(r);
  sink_.load_state(r);
  piv_.load_state(r);
  flow_width_.load_state(r);
  mass_flow_.load_state(r);
  if (r.pod<std::uint64_t>() != rods_.size())
    throw InputError("corrupt checkpoint (number of metering rods differs from the case)");
  for (MeteringRod& rod : rods_) rod.load_state(r);
  if ((r.pod<std::uint8_t>() != 0) != (trajectory_ != nullptr))
    throw InputError("corrupt checkpoint (trajectory band differs from the case)");
  if (trajectory_) trajectory_->load_state(r);
  r.pod(next_sample_s_);
  samples_ = r.pod<std::uint64_t>();
}

}  // namespace burden::dem
