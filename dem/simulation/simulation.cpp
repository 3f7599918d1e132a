#include "dem/simulation/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/particles/particle_skin.hpp"
#include "dem/simulation/domain.hpp"
#include "dem/simulation/force_loop.hpp"
#include "dem/simulation/pair_table.hpp"


namespace burden::dem {

// Loops over particles run threaded only above this size: below it, starting the threads
// costs more than the loop body (the force loop uses the same bound).
constexpr std::size_t kMinParticlesPerThreadedLoop = 256;

struct Simulation::ForceKernel {
  PairTable pairs;
  ForceLoopFn loop = nullptr;
  ForceScratch scratch;
};

Simulation::Simulation(MaterialTable materials, SimulationSettings settings)
    : materials_(std::move(materials)), settings_(std::move(settings)),
      kernel_(std::make_unique<ForceKernel>()) {
  settings_.contact.validate("case");
  kernel_->loop = make_force_loop(settings_.contact.normal, settings_.contact.tangential,
                                  settings_.contact.rolling);
  if (settings_.threads > 0) omp_set_num_threads(settings_.threads);
  if (settings_.time_step_s < 0)
    throw InputError(fmt::format("key 'simulation.time_step_s': expected >= 0 (0 = automatic), "
                                 "found {}", settings_.time_step_s));
  if (settings_.min_radius_m > 0) initialise();
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;

void Simulation::initialise() {
  ParticleScale scale;
  scale.min_radius_m = settings_.min_radius_m;
  scale.max_radius_m = std::max(settings_.max_radius_m, settings_.min_radius_m);
  scale.min_density_kg_per_m3 = settings_.min_density_kg_per_m3;
  scale.impact_velocity_m_per_s = settings_.impact_velocity_m_per_s;
  if (!(scale.min_radius_m > 0)) {
    // Radius range not stated: take it from the particles present now.
    if (particles_.empty())
      throw InputError("the particle radius range is unknown: set the smallest and largest "
                       "radius of the case (SimulationSettings::min_radius_m/max_radius_m) or "
                       "insert particles before the first step");
    const auto [lo, hi] = std::minmax_element(particles_.radius.begin(), particles_.radius.end());
    scale.min_radius_m = *lo;
    scale.max_radius_m = *hi;
  }
  kernel_->pairs = PairTable(materials_, settings_.contact, scale);
  const double t_c = kernel_->pairs.shortest_contact_duration();
  // At least 20 steps per contact (DESIGN.md); automatic: 25, a margin for faster impacts.
  constexpr double kMinStepsPerContact = 20.0;
  constexpr double kAutoStepsPerContact = 25.0;
  if (settings_.time_step_s > 0) {
    if (settings_.time_step_s > t_c / kMinStepsPerContact)
      throw InputError(fmt::format(
          "key 'simulation.time_step_s': {:.4g} s is too large: the shortest contact lasts "
          "{:.4g} s and needs at least {} steps, i.e. a time step <= {:.4g} s (or a softer "
          "contact for a longer one: lower youngs_modulus_Pa / normal_stiffness_N_per_m)",
          settings_.time_step_s, t_c, kMinStepsPerContact, t_c / kMinStepsPerContact));
    dt_ = settings_.time_step_s;
  } else {
    dt_ = t_c / kAutoStepsPerContact;
  }
  const double skin = settings_.skin_m > 0 ? settings_.skin_m : 0.2 * scale.min_radius_m;
  neighbors_.set_skin(skin);
  walls_.set_radius_bound(scale.max_radius_m);
  initialised_ = true;
}

double Simulation::shortest_contact_duration() const {
  return kernel_->pairs.shortest_contact_duration();
}

double Simulation::time_step() const { return dt_; }

void Simulation::rebuild_if_needed(double max_speed_per_skin) {
  if (check_drift_bound(max_speed_per_skin) != DriftCheck::holds) settle_drift();
}

// The exact measures (two passes over the positions and those at the build) only where a bound
// might cross its threshold. The margin covers the rounding of the drift and of the bounds.
// Which steps take the exact passes depends on the run since the build alone, so a restart (at
// a build) rebuilds on the same steps.
constexpr double kDriftMargin = 1.0 + 1e-6;

Simulation::DriftCheck Simulation::check_drift_bound(double max_speed_per_skin) {
  // Rebuilt when a left-out pair or wall element could touch (NeighborList::Drift).
  const double skin = neighbors_.skin();
  const double wall_moved = walls_.max_displacement_since_build();
  // No particle of skin level L moved farther than dt × that speed × its skin multiple.
  const double step = dt_ * max_speed_per_skin;
  drift_bound_.largest += step * skin_multiple(kMaxSkinLevel);
  for (int L = 0; L < NeighborList::Drift::kLevels; ++L) {
    const double moved = step * skin_multiple(static_cast<std::uint8_t>(L));
    drift_bound_.spread[L] += moved;  // about the last exact pass's centre, a valid centre
    drift_bound_.absolute[L] += moved;
  }
  if (!neighbors_.built_for(particles_)) return DriftCheck::stale;
  if (drift_bound_.could_miss(skin / kDriftMargin, wall_moved)) return DriftCheck::measure;
  drift_m_ = drift_bound_.largest;
  return DriftCheck::holds;
}

bool Simulation::take_exact_drift(const NeighborList::Drift& exact) {
  drift_bound_ = exact;
  if (exact.could_miss(neighbors_.skin(), walls_.max_displacement_since_build())) {
    rebuild_due_ = true;
    return false;
  }
  drift_m_ = exact.largest;
  return true;
}

void Simulation::settle_drift() {
  const bool due = rebuild_due_ || !take_exact_drift(neighbors_.drift(particles_));
  rebuild_due_ = false;
  if (due) rebuild();
}

const std::vector<char>* Simulation::mark_for_sinks() {
  if (sinks_.empty()) return nullptr;
  remove_.assign(particles_.size(), 0);
  for (auto& sink : sinks_) sink(particles_, time_s_, remove_);
  return &remove_;
}

void Simulation::build_lists(const std::vector<char>* remove) {
  if (domain_) {
    const SkinLevelsOverRanks over{
        domain_->rank_count(), [this](std::vector<double>& v) { domain_->max(v); },
        [this](const std::vector<double>& v) { return domain_->gather_all(v); }};
    choose_skin_levels(particles_, 0.9, &over);
  } else {
    choose_skin_levels(particles_);
  }
  neighbors_.build(particles_, true, remove);
  walls_.build_candidates(particles_, neighbors_.skin(), &neighbors_.previous_row());
  drift_m_ = 0.0;
  drift_bound_ = {};  // nothing moved
}

void Simulation::rebuild(StageTimes* clock) { rebuild_with(mark_for_sinks(), clock); }

void Simulation::rebuild_with(const std::vector<char>* sink_flags, StageTimes* clock) {
  if (!domain_) {
    build_lists(sink_flags);
    return;
  }
  const auto mark = [clock](Stage s) {
    if (clock) clock->mark(s);
  };
  if (!sink_flags) remove_.assign(particles_.size(), 0);
  mark(Stage::neighbor);
  // The work between two ghost motions (kicks, drift, contacts): the part of a step the
  // ranks must share evenly, as every step has a point where they wait for one another.
  const Domain::WorkSoFar done{
      stage_times_.seconds(Stage::integrate) + stage_times_.seconds(Stage::forces), steps_};
  domain_->migrate(particles_, neighbors_, walls_, remove_, done);
  mark(Stage::comm);
  build_lists(&remove_);
  mark(Stage::neighbor);
  domain_->exchange_ghosts(particles_, neighbors_, walls_);
  mark(Stage::comm);
}

std::size_t Simulation::flush_sinks() {
  const std::vector<char>* remove = mark_for_sinks();
  if (domain_ && initialised_) {
    // Collective: every rank rebuilds, whether its sinks took anything or not.
    const std::size_t taken =
        remove ? static_cast<std::size_t>(std::count(remove->begin(), remove->end(), char(1))) : 0;
    rebuild_with(remove);
    return taken;
  }
  if (!remove || std::find(remove->begin(), remove->end(), char(1)) == remove->end()) return 0;
  const std::size_t before = particles_.size();
  if (initialised_)
    build_lists(remove);
  else
    particles_.remove_if([&](std::size_t i) { return (*remove)[i] != 0; });
  return before - particles_.size();
}

void Simulation::insert_particles(
    const std::function<bool(const ParticleStore&, std::size_t)>& near,
    const std::function<void(ParticleStore&)>& place) {
  if (!domain_) {
    place(particles_);
    return;
  }
  switch (domain_->insert(particles_, near, place, drift_m_)) {
    case Domain::Inserted::none: break;
    case Domain::Inserted::in_place:
      // Each rank appends its own new particles (absorb_insertions); the bounds widen on every
      // rank alike, whether it got any or not, as the rebuild test must decide alike.
      widen_drift_bound_for_insertion();
      break;
    case Domain::Inserted::rebuild: rebuild_due_ = true; break;  // the same on every rank
  }
}

void Simulation::widen_drift_bound_for_insertion() {
  // The new particles (base skin, not moved yet) join the bounds: about the centre of the
  // last exact pass they are as far off as that centre itself.
  drift_bound_.spread[0] = std::max(drift_bound_.spread[0], drift_bound_.centre.norm());
  drift_bound_.absolute[0] = std::max(drift_bound_.absolute[0], 0.0);
}

void Simulation::absorb_insertions() {
  // More particles inserted since the build than this are cheaper in a full rebuild (a batch
  // is searched against the earlier batches and itself directly: quadratic in their number).
  constexpr std::size_t kMaxAppended = 4096;
  ParticleStore& p = particles_;
  if (!neighbors_.can_append(p) || p.size() == neighbors_.rows()) return;
  if (p.size() - neighbors_.built_rows() > kMaxAppended) return;  // the stale list rebuilds
  neighbors_.append(p, drift_m_);
  walls_.append_candidates(p, neighbors_.skin());
  if (!domain_) widen_drift_bound_for_insertion();  // on ranks insert_particles did, on all
}

HalfKick Simulation::half_kick() const {
  HalfKick k;
  k.h = 0.5 * dt_;
  k.g = settings_.gravity_m_per_s2;
  k.drag = particles_.coupled();
  k.extra_force = coupling_extra_force_;
  k.rolling = settings_.contact.rolling != "none";
  return k;
}

double Simulation::kick_and_drift() { return kick_pass(KickPass::first); }

double Simulation::kick_pass(KickPass pass) {
  ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const HalfKick second = half_kick();
  HalfKick first = second;
  first.clear_forces = true;  // the force loop that follows starts from zero
  const double dt = dt_;
  // The largest speed per skin, not the displacement since the build: that would stream the
  // positions at the build through the cache every step (see rebuild_if_needed).
  double max_v2 = 0.0;
  // Each thread its block of chunks (ForceScratch::block_rows): the rows it gave their second
  // half kick in the last force loop and holds in its cache, the particles appended since
  // going with the last block; equal contiguous blocks before the first force loop.
  // half_kick_range: a vector loop where it can be.
  const int threads = n >= kMinParticlesPerThreadedLoop ? omp_get_max_threads() : 1;
  ForceScratch& s = kernel_->scratch;
  // (chunk_threads is set with the chunks and the blocks, by the force loop.)
  const bool blocks = threads > 1 && s.chunk_threads == threads && s.chunk.back() <= n &&
                      s.blocks.threads() == threads;
#pragma omp parallel num_threads(threads) reduction(max : max_v2)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    auto [lo, hi] = blocks ? s.block_rows(static_cast<int>(t), n)
                           : std::pair<std::size_t, std::size_t>{n * t / team, n * (t + 1) / team};
    const double busy_from = omp_get_wtime();
    switch (pass) {
      case KickPass::first: max_v2 = half_kick_range(p, lo, hi, first, dt); break;
      case KickPass::across_steps:
        max_v2 = half_kicks_across_steps(p, lo, hi, second, first, dt);
        break;
      case KickPass::second: half_kick_range(p, lo, hi, second, 0.0); break;
    }
    if (blocks) s.blocks.add_busy(static_cast<int>(t), omp_get_wtime() - busy_from);
  }
  return std::sqrt(max_v2);
}

void Simulation::compute_forces(bool kick, bool cleared) {
  // After the step's first half kick the accumulators are zero (kick_and_drift cleared them);
  // otherwise the force loop zeroes them itself.
  const HalfKick k = half_kick();
  ForceLoopInput in{particles_, neighbors_, walls_, kernel_->pairs, dt_, kick ? &k : nullptr,
                    cleared};
  kernel_->loop(in, kernel_->scratch);
}

std::uint64_t Simulation::fused_steps(std::uint64_t steps) {
  const HalfKick second = half_kick();
  HalfKick first = second;
  first.clear_forces = true;  // the contacts that follow start from zero
  ForceLoopInput in{particles_, neighbors_, walls_, kernel_->pairs, dt_, &second, true};
  in.first_kick = &first;
  in.drift_dt = dt_;
  in.steps = steps;
  in.go_on = [this](double max_speed_per_skin) {
    time_s_ += dt_;
    walls_.update(time_s_);
    switch (check_drift_bound(max_speed_per_skin)) {
      case DriftCheck::holds: return StepStart::go;
      case DriftCheck::measure: return StepStart::measure_drift;
      case DriftCheck::stale: break;
    }
    return StepStart::stop;
  };
  in.drift_holds = [this](const NeighborList::Drift& exact) { return take_exact_drift(exact); };
  return kernel_->loop(in, kernel_->scratch);
}

std::uint64_t Simulation::steps_between_hooks() const {
  std::uint64_t steps = std::numeric_limits<std::uint64_t>::max();
  for (const auto* hooks : {&pre_step_, &post_step_})
    for (const ScheduledHook& h : *hooks)
      steps = std::min<std::uint64_t>(steps, h.every ? std::max<std::uint64_t>(1, h.every(*this)) : 1);
  return steps;
}

std::uint64_t Simulation::steps_to_reach(double t_s) const {
  if (!(dt_ > 0)) return 1;
  // After j steps time() is t + j Δt to rounding; the hook acts once j >= u. Steps 1 .. K-1
  // must stay below u: K = floor(u) keeps them a whole step below it.
  const double u = (t_s - time_s_) / dt_ - 0.5;
  if (!(u >= 2.0)) return 1;
  constexpr double kMost = 1e15;  // any batch is far shorter (the caller caps it)
  return static_cast<std::uint64_t>(std::floor(std::min(u, kMost)));
}

NeighborList::Drift Simulation::drift_over_ranks() {
  const ParticleStore& p = particles_;
  NeighborList::DriftPart part;
  neighbors_.drift_box(p, 0, p.size(), part);
  // The box's lower corner as a maximum of its negative: one reduction for all of it.
  std::vector<double> m;
  for (int d = 0; d < 3; ++d) m.push_back(-part.lo[d]);
  for (int d = 0; d < 3; ++d) m.push_back(part.hi[d]);
  m.insert(m.end(), part.absolute_sq.begin(), part.absolute_sq.end());
  domain_->max(m);
  for (int d = 0; d < 3; ++d) {
    part.lo[d] = -m[d];
    part.hi[d] = m[3 + d];
  }
  std::copy(m.begin() + 6, m.end(), part.absolute_sq.begin());
  const Vec3 centre = NeighborList::drift_centre(&part, 1);
  neighbors_.drift_spread(p, 0, p.size(), centre, part);
  std::vector<double> spread(part.spread_sq.begin(), part.spread_sq.end());
  domain_->max(spread);
  std::copy(spread.begin(), spread.end(), part.spread_sq.begin());
  return NeighborList::drift_of(&part, 1, centre);
}

std::uint64_t Simulation::domain_steps(std::uint64_t steps) {
  StageTimes& clock = stage_times_;
  double max_speed_per_skin = kick_and_drift();
  for (std::uint64_t k = 0; k < steps; ++k) {
    time_s_ += dt_;
    walls_.update(time_s_);
    clock.mark(Stage::integrate);
    domain_->move_ghosts(particles_);
    // The rebuild test on every rank's measures, so that all decide alike: the drift bounds
    // advance by the fastest particle of any rank, and the exact passes are taken over all.
    std::vector<double> m{max_speed_per_skin, neighbors_.built_for(particles_) ? 0.0 : 1.0};
    domain_->max(m);
    clock.mark(Stage::comm);
    bool due = m[1] > 0.0 || rebuild_due_;
    if (check_drift_bound(m[0]) != DriftCheck::holds && !due)
      due = !take_exact_drift(drift_over_ranks());
    rebuild_due_ = false;
    if (due) rebuild(&clock);
    clock.mark(Stage::neighbor);
    // The contacts across the faces into the forces the first half kick cleared, then the
    // owned contacts added to them; then this step's second half kick and, within the batch,
    // the next step's first half kick and drift in the same pass (as the region without ranks
    // does: the two kicks streamed a rank's arrays twice, a fifth of its time on the trough).
    domain_->add_ghost_forces(particles_, kernel_->pairs, dt_);
    compute_forces(false, true);
    const bool last = k + 1 == steps;
    max_speed_per_skin = kick_pass(last ? KickPass::second : KickPass::across_steps);
    clock.mark(Stage::forces);
  }
  return steps;
}

Simulation::Advanced Simulation::advance(std::uint64_t max_steps) {
  StageTimes& clock = stage_times_;
  const std::uint64_t batch = std::max<std::uint64_t>(1, std::min(max_steps, steps_between_hooks()));
  clock.start();  // what happened between steps is the caller's to charge
  for (auto& h : pre_step_) h.call(*this);
  if (!initialised_) initialise();
  clock.mark(Stage::feed);
  // With a domain too the inserted particles go in place (the ghosts already sent anew where
  // they are near a face), unless insert_particles set a rebuild due on every rank (an
  // insertion before the first rebuild, with no ghosts to go on from).
  if (!domain_ || !rebuild_due_) absorb_insertions();
  clock.mark(Stage::neighbor);
  Advanced done{0, particles_.size()};
  if (domain_) {
    done.steps = domain_steps(batch);
    steps_ += done.steps;
    for (auto& h : post_step_) h.call(*this);
    clock.mark(Stage::instruments);
    return done;
  }
  // One parallel region for the batch's steps where the lists are current (most steps): first
  // half kick and drift, the rebuild test (with the exact drift passes where the bounds cannot
  // tell), contacts, second half kick, and again. Where the lists are not current (the first
  // step, an insertion batch too large to append) or a rebuild is due, the rebuild runs
  // between two regions, and the batch ends.
  const bool lists_current = neighbors_.built_for(particles_) &&
                             neighbors_.rows() == particles_.size();
  bool forces_done = false;
  if (lists_current) {
    done.steps = fused_steps(batch);
    steps_ += done.steps;
    forces_done = done.steps == batch;
    clock.mark_split(Stage::integrate, kernel_->scratch.first_kick_seconds,
                     done.steps > 0 ? Stage::forces : Stage::integrate);
    clock.move(done.steps > 0 ? Stage::forces : Stage::integrate, Stage::neighbor,
               kernel_->scratch.drift_seconds);
    if (!forces_done) {
      settle_drift();
      clock.mark(Stage::neighbor);
    }
  } else {
    const double max_speed_per_skin = kick_and_drift();
    time_s_ += dt_;
    walls_.update(time_s_);
    clock.mark(Stage::integrate);
    rebuild_if_needed(max_speed_per_skin);
    clock.mark(Stage::neighbor);
  }
  if (!forces_done) {
    compute_forces(true, true);  // and the second half kick
    clock.mark(Stage::forces);
    ++steps_;
    ++done.steps;
  }
  for (auto& h : post_step_) h.call(*this);
  clock.mark(Stage::instruments);
  return done;
}

void Simulation::run(std::uint64_t n_steps) {
  for (std::uint64_t k = 0; k < n_steps;) k += advance(n_steps - k).steps;
}

double Simulation::kinetic_energy() const {
  const ParticleStore& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * p.v[i].squaredNorm() + 0.5 * p.inertia[i] * p.omega[i].squaredNorm();
  return e;
}

double Simulation::potential_energy() const {
  const ParticleStore& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) e -= p.mass[i] * settings_.gravity_m_per_s2.dot(p.x[i]);
  return e;
}

double Simulation::contact_elastic_energy() {
  if (settings_.contact.normal != "linear" || !initialised_) return 0.0;
  const ParticleStore& p = particles_;
  double e = 0.0;
  const auto& off = neighbors_.offsets();
  const auto& partner = neighbors_.partner();
  for (std::size_t i = 0; i + 1 < off.size() && i < p.size(); ++i)
    for (Index k = off[i]; k < off[i + 1]; ++k) {
      const Index j = partner[k];
      const double overlap = p.radius[i] + p.radius[j] - (p.x[i] - p.x[j]).norm();
      if (overlap > 0) e += 0.5 * kernel_->pairs(p.material[i], p.material[j]).k_n * overlap * overlap;
    }
  constexpr int kMax = 16;
  WallTouch touch[kMax];
  for (std::size_t i = 0; i < p.size() && walls_.size() > 0; ++i) {
    const int k = walls_.touches(static_cast<Index>(i), p, touch, kMax);
    for (int c = 0; c < k; ++c)
      e += 0.5 * kernel_->pairs(p.material[i], touch[c].material).k_n * touch[c].overlap_m *
           touch[c].overlap_m;
  }
  return e;
}

std::size_t Simulation::particles_bytes() const {
  std::size_t total = 0;
  particles_.for_each_array([&](const auto& a) { total += a.capacity() * sizeof(a[0]); });
  return total;
}

Simulation::MemoryParts Simulation::memory_parts() const {
  return {neighbors_.bytes(), walls_.bytes(), kernel_->scratch.bytes()};
}

const ForceScratch& Simulation::force_scratch() const { return kernel_->scratch; }

std::size_t Simulation::bytes() const {
  const MemoryParts m = memory_parts();
  return m.neighbor_list + m.walls + m.contact_scratch;
}

}  // namespace burden::dem
