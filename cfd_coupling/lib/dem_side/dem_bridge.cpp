#include "cfd_coupling/lib/dem_side/dem_bridge.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unordered_set>

#include "dem/app/assemble.hpp"
#include "dem/app/case_summary.hpp"
#include "dem/app/ranks.hpp"
#include "dem/app/restart.hpp"
#include "dem/app/version.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/json_summary.hpp"
#include "dem/io/toml_access.hpp"
#include "dem/particles/particle_store.hpp"
#include "dem/simulation/simulation.hpp"

namespace burden::coupling {

using dem::Vec3;

struct DemBridge::Impl {
  app::AssembledCase a;
  std::unordered_set<std::uint64_t> frozen;  // ids of particles held still
  nlohmann::json charging_pieces;            // ChargingRun::finish's summary (null before)
  dem::Simulation& sim() const { return *a.sim; }
};

namespace {

Vector3 to_array(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Vec3 to_vec(const Vector3& a) { return Vec3(a[0], a[1], a[2]); }

int require_material(const dem::MaterialTable& mats, const toml::table& t,
                     const dem::TomlContext& c) {
  const std::string name = dem::require_string(t, "material", c);
  const int index = mats.find(name);
  if (index < 0) dem::throw_input_error(c, "material", "the name of a case-file material", name);
  return index;
}

using FrozenIds = std::unordered_set<std::uint64_t>;

void add_particle(dem::Simulation& sim, FrozenIds& frozen_ids, const Vec3& x, const Vec3& v,
                  double diameter, int material, bool frozen) {
  dem::NewParticle p;
  p.position = x;
  p.velocity = frozen ? Vec3::Zero() : v;
  p.radius_m = 0.5 * diameter;
  p.material = material;
  p.density_kg_per_m3 = sim.materials()[material].density_kg_per_m3;
  const auto id = sim.particles().add(p);
  if (frozen) frozen_ids.insert(static_cast<std::uint64_t>(id));
}

/// The placement file's particles, added to this rank's store (on several ranks every rank adds
/// them all alike, so that the ids, the frozen set and the radius range agree; from_case_file
/// then leaves them to rank 0).
void place_particles(dem::Simulation& sim, FrozenIds& frozen_ids, const std::string& path) {
  const toml::table root = dem::parse_toml_file(path);
  const dem::TomlContext top{path, ""};
  dem::reject_unknown_keys(root, {"particles", "lattices"}, top);
  const dem::MaterialTable& mats = sim.materials();
  const dem::TomlContext pc = top.child("particles");
  for (const toml::table* t : dem::get_table_array(root, "particles", top)) {
    add_particle(sim, frozen_ids, dem::require_vec3(*t, "position_m", pc),
                 dem::get_vec3(*t, "velocity_m_per_s", Vec3::Zero(), pc),
                 dem::require_double(*t, "diameter_m", pc), require_material(mats, *t, pc),
                 dem::get_bool(*t, "frozen", false, pc));
  }
  const dem::TomlContext lc = top.child("lattices");
  for (const toml::table* t : dem::get_table_array(root, "lattices", top)) {
    const Vec3 lo = dem::require_vec3(*t, "min_m", lc), hi = dem::require_vec3(*t, "max_m", lc);
    const double a = dem::require_double(*t, "spacing_m", lc);
    const double d = dem::require_double(*t, "diameter_m", lc);
    if (!(a > 0) || d > a)
      dem::throw_input_error(lc, "spacing_m", "> 0 and >= diameter_m", std::to_string(a));
    const int material = require_material(mats, *t, lc);
    const bool frozen = dem::get_bool(*t, "frozen", false, lc);
    // Rounding guards against a box that is a whole number of spacings up to round-off.
    int n[3];
    for (int k = 0; k < 3; ++k) n[k] = static_cast<int>(std::floor((hi[k] - lo[k]) / a + 1e-9));
    for (int i = 0; i < n[0]; ++i)
      for (int j = 0; j < n[1]; ++j)
        for (int k = 0; k < n[2]; ++k)
          add_particle(sim, frozen_ids, lo + a * Vec3(i + 0.5, j + 0.5, k + 0.5), Vec3::Zero(), d,
                       material, frozen);
  }
}

}  // namespace

std::unique_ptr<DemBridge> DemBridge::from_case_file(const std::string& case_path,
                                                     const std::vector<std::string>& overrides,
                                                     const std::string& placement_path) {
  auto impl = std::make_unique<Impl>();
  impl->a = app::assemble_case(case_path, overrides);
  impl->sim().particles().enable_coupling();  // drag arrays (a gas-off run has none)
  app::decompose_for_ranks(impl->a);  // several ranks (burdenFoam -parallel): as burden run
  if (!placement_path.empty()) place_particles(impl->sim(), impl->frozen, placement_path);
  if (!impl->frozen.empty()) {
    Impl* self = impl.get();
    impl->sim().add_post_step([self](dem::Simulation& sim) {
      dem::ParticleStore& p = sim.particles();
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (self->frozen.count(static_cast<std::uint64_t>(p.id[i])) == 0) continue;
        p.v[i].setZero();
        p.omega[i].setZero();
      }
    });
  }
  // The time step is needed before the first step (fluid step = couplingInterval x DEM step);
  // without a [pour] the radius range comes from the placed particles, alike on every rank.
  if (!impl->sim().initialised()) impl->sim().initialise();
  // Rank 0 keeps the placed particles: the first step's cut hands them to their ranks.
  if (app::ranks().many() && !app::ranks().root())
    impl->sim().particles().remove_if([](std::size_t) { return true; });
  return std::unique_ptr<DemBridge>(new DemBridge(std::move(impl)));
}

DemBridge::DemBridge(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DemBridge::~DemBridge() = default;

std::size_t DemBridge::size() const { return impl_->sim().particles().size(); }
Vector3 DemBridge::position(std::size_t i) const { return to_array(impl_->sim().particles().x[i]); }
Vector3 DemBridge::velocity(std::size_t i) const { return to_array(impl_->sim().particles().v[i]); }
double DemBridge::radius(std::size_t i) const { return impl_->sim().particles().radius[i]; }
double DemBridge::mass(std::size_t i) const { return impl_->sim().particles().mass[i]; }
std::uint64_t DemBridge::id(std::size_t i) const {
  return static_cast<std::uint64_t>(impl_->sim().particles().id[i]);
}

bool DemBridge::frozen(std::size_t i) const {
  return impl_->frozen.count(static_cast<std::uint64_t>(impl_->sim().particles().id[i])) != 0;
}

int DemBridge::rank() const { return app::ranks().rank(); }
int DemBridge::rank_count() const { return app::ranks().size(); }
std::vector<std::string> DemBridge::exchange(const std::vector<std::string>& send) const {
  return app::ranks().comm().exchange(send);
}

void DemBridge::set_coupling(std::size_t i, double drag_K_kg_per_s, const Vector3& gas_velocity,
                             const Vector3& extra_force_N) {
  dem::ParticleStore& p = impl_->sim().particles();
  p.drag_K[i] = drag_K_kg_per_s;
  p.drag_u[i] = to_vec(gas_velocity);
  p.extra_force[i] = to_vec(extra_force_N);
}

void DemBridge::apply_extra_forces(bool applied) {
  impl_->sim().set_coupling_extra_force(applied);
}

double DemBridge::drag_K(std::size_t i) const { return impl_->sim().particles().drag_K[i]; }

Vector3 DemBridge::take_drag_impulse(std::size_t i) {
  dem::ParticleStore& p = impl_->sim().particles();
  const Vector3 out = to_array(p.drag_impulse[i]);
  p.drag_impulse[i].setZero();
  return out;
}

void DemBridge::apply_impulse(std::size_t i, const Vector3& impulse_N_s) {
  dem::ParticleStore& p = impl_->sim().particles();
  if (impl_->frozen.count(static_cast<std::uint64_t>(p.id[i])) != 0) return;
  p.v[i] += to_vec(impulse_N_s) / p.mass[i];
}

void DemBridge::advance(std::uint64_t n_steps) { impl_->sim().run(n_steps); }
double DemBridge::time_step_s() const { return impl_->sim().time_step(); }
double DemBridge::time_s() const { return impl_->sim().time(); }
double DemBridge::end_time_s() const { return impl_->a.end_time_s(); }

void DemBridge::finish(const std::string& case_dir) {
  if (impl_->a.charging) impl_->charging_pieces = impl_->a.charging->finish(case_dir);
}

Vector3 DemBridge::total_momentum() const {
  const dem::ParticleStore& p = impl_->sim().particles();
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.mass[i] * p.v[i];
  std::vector<double> total{sum.x(), sum.y(), sum.z()};
  app::ranks().sum(total);
  return {total[0], total[1], total[2]};
}

void DemBridge::write_particles_csv(const std::string& path) const {
  const dem::ParticleStore& own = impl_->sim().particles();
  const bool many = app::ranks().many();
  const dem::ParticleStore gathered = many ? app::gather_to_root(own) : dem::ParticleStore();
  if (!app::ranks().root()) return;
  const dem::ParticleStore& p = many ? gathered : own;
  std::ofstream out(path);
  if (!out) throw dem::InputError("cannot write " + path);
  out.precision(17);
  out << "id,x,y,z,vx,vy,vz,d\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    out << p.id[i] << ',' << p.x[i].x() << ',' << p.x[i].y() << ',' << p.x[i].z() << ','
        << p.v[i].x() << ',' << p.v[i].y() << ',' << p.v[i].z() << ',' << 2.0 * p.radius[i]
        << '\n';
  }
}

void DemBridge::write_summary(const std::string& path, const std::string& status,
                              double wall_time_s, const Entries& parts,
                              const Entries& exchange) const {
  dem::RunSummary s(path);
  app::fill_case_summary(s, impl_->a, status, impl_->charging_pieces);
  s.set("coupled", true);
  s.set("wall_time_s", wall_time_s);
  const auto object = [](const Entries& entries) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& [name, value] : entries) o[name] = value;
    return o;
  };
  if (!parts.empty()) s.set("coupled_wall_time_by_part_s", object(parts));
  if (!exchange.empty()) s.set("coupled_exchange", object(exchange));
  if (app::ranks().root()) s.save();
}

void DemBridge::write_checkpoint(const std::string& path) const {
  // Taken at a fluid write time, not at a neighbor-list rebuild: the restart re-sorts the
  // store, so the coupled continuation agrees to round-off, not bit for bit (docs/restart.md).
  // On several ranks made whole on rank 0, as burden run's checkpoints on ranks.
  dem::Checkpoint c = app::gather_checkpoint(impl_->sim(), dem::capture_simulation(impl_->sim()));
  app::save_run_state(impl_->a, app::RunProgressState{}, c);
  if (app::ranks().root()) dem::write_checkpoint(path, c);
}

void DemBridge::restore_checkpoint(const std::string& path) {
  const dem::Checkpoint c = dem::read_checkpoint(path);
  app::load_run_state(impl_->a, c, path);
  if (app::ranks().many())
    app::restore_case_on_ranks(impl_->a, c, path);
  else
    dem::restore_simulation(impl_->sim(), c, path);
}

}  // namespace burden::coupling
