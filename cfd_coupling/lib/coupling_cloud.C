// One translation unit for the OpenFOAM side of the coupling (settings, locator, exchange):
// each OpenFOAM TU costs 15-25 s and 0.5 GB to compile.
#include "cfd_coupling/lib/coupling_cloud.H"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "fvcReconstruct.H"
#include "indexedOctree.H"
#include "interpolation.H"
#include "treeDataCell.H"
#include "volPointInterpolation.H"
#include "zeroGradientFvPatchFields.H"

namespace burden::coupling {

using namespace Foam;

// ---------------------------------------------------------------------------- settings

namespace {

[[noreturn]] void bad_choice(const dictionary& dict, const word& key, const word& found,
                             const wordList& valid) {
  FatalIOErrorInFunction(dict) << "couplingProperties: key '" << key << "': unknown value '"
                               << found << "'; valid values: " << valid << exit(FatalIOError);
  std::abort();
}

word choice(const dictionary& dict, const word& key, const word& fallback, const wordList& valid) {
  const word value = dict.lookupOrDefault<word>(key, fallback);
  if (!valid.found(value)) bad_choice(dict, key, value, valid);
  return value;
}

}  // namespace

CouplingSettings CouplingSettings::read(const dictionary& dict) {
  CouplingSettings s;
  s.coupling_on = dict.lookupOrDefault<Switch>("coupling", true);
  s.interval = dict.get<label>("couplingInterval");
  if (s.interval < 1) {
    FatalIOErrorInFunction(dict) << "couplingProperties: key 'couplingInterval': expected an "
                                 << "integer >= 1 (DEM sub-steps per fluid step), found "
                                 << s.interval << exit(FatalIOError);
  }
  s.model = choice(dict, "modelType", "B", {"A", "B"}) == "A" ? ModelType::A : ModelType::B;
  s.void_fraction_model = choice(dict, "voidFractionModel", "centre", {"centre", "divided"}) ==
                                  "centre"
                              ? VoidFractionModel::centre
                              : VoidFractionModel::divided;
  s.min_void_fraction = dict.lookupOrDefault<scalar>("minVoidFraction", kDefaultMinVoidFraction);
  if (!(s.min_void_fraction > 0 && s.min_void_fraction < 1)) {
    FatalIOErrorInFunction(dict) << "couplingProperties: key 'minVoidFraction': expected a "
                                 << "value in (0, 1), found " << s.min_void_fraction
                                 << exit(FatalIOError);
  }
  const word drag_name = dict.get<word>("dragModel");
  try {
    s.drag.law = drag::drag_law_from_name(drag_name);
  } catch (const std::invalid_argument&) {
    wordList valid;
    for (const auto& n : drag::drag_law_names()) valid.append(word(n));
    bad_choice(dict, "dragModel", drag_name, valid);
  }
  const dictionary coeffs = dict.subOrEmptyDict(drag_name + "Coeffs");
  if (s.drag.law == drag::DragLaw::di_felice) {
    s.drag.di_felice_cd =
        choice(coeffs, "singleParticleCd", "Dallavalle", {"Dallavalle", "SchillerNaumann"}) ==
                "Dallavalle"
            ? drag::DiFeliceSingleCd::dallavalle
            : drag::DiFeliceSingleCd::schiller_naumann;
  }
  if (s.drag.law == drag::DragLaw::gidaspow) {
    s.drag.gidaspow_blend = choice(coeffs, "blending", "smooth", {"smooth", "switch"}) == "smooth"
                                ? drag::GidaspowBlend::smooth
                                : drag::GidaspowBlend::switch_at_limit;
  }
  s.implicit = dict.lookupOrDefault<Switch>("implicit", true);
  s.interpolation = choice(dict, "interpolation", kDefaultGasInterpolation,
                           {"cell", "cellPoint", "cellPointFace"});
  s.gas_density_kg_per_m3 = dict.get<scalar>("rhoGas");
  if (!(s.gas_density_kg_per_m3 > 0)) {
    FatalIOErrorInFunction(dict) << "couplingProperties: key 'rhoGas': expected a density > 0 "
                                 << "[kg/m3], found " << s.gas_density_kg_per_m3
                                 << exit(FatalIOError);
  }
  s.dem_case = dict.get<fileName>("demCase");
  for (const string& o : dict.lookupOrDefault<List<string>>("demOverrides", List<string>())) {
    s.dem_overrides.push_back(o);
  }
  s.dem_particles = dict.lookupOrDefault<fileName>("demParticles", fileName());
  return s;
}

// ----------------------------------------------------------------------------- locator

namespace {
// A walk longer than this is slower than the search (the particle jumped far).
constexpr label kMaxWalkSteps = 64;
}  // namespace

ParticleLocator::ParticleLocator(const fvMesh& mesh)
    : mesh_(mesh), bounds_(mesh.points(), false),
      unit_normals_(mesh.faceAreas() / mag(mesh.faceAreas())) {
  (void)mesh.cellTree();
  (void)mesh.tetBasePtIs();
}

scalar ParticleLocator::beyond_face(label c, label f, const point& p) const {
  vector n = unit_normals_[f];
  if (mesh_.faceOwner()[f] != c) n = -n;
  return (p - mesh_.faceCentres()[f]) & n;
}

label ParticleLocator::walk(label start, const point& p) const {
  label c = start;
  const labelUList& own = mesh_.faceOwner();
  const labelUList& nei = mesh_.faceNeighbour();
  for (label step = 0; step < kMaxWalkSteps; ++step) {
    // Leave through the face the point lies furthest beyond (outward normal distance).
    label exit_face = -1;
    scalar furthest = 0;
    for (const label f : mesh_.cells()[c]) {
      const scalar dist = beyond_face(c, f, p);
      if (dist > furthest) {
        furthest = dist;
        exit_face = f;
      }
    }
    // Beyond none of its faces' planes: inside the cell (polyMesh's FACE_PLANES test). Its
    // tet-decomposition test on top of this (pointInCell's default) was a tenth of the
    // coupled demo's run time: seven points a particle (the divided void fraction), every
    // fluid step.
    if (exit_face < 0) return c;
    if (exit_face >= mesh_.nInternalFaces()) return -1;  // boundary or processor face
    c = own[exit_face] == c ? nei[exit_face] : own[exit_face];
  }
  return -1;
}

label ParticleLocator::locate_from(label start, const point& p) const {
  if (start >= 0) {
    const label c = walk(start, p);
    if (c >= 0) return c;
  }
  if (!bounds_.contains(p)) return -1;
  ++fallbacks_;
  return mesh_.findCell(p);
}

void ParticleLocator::begin_exchange() {
  previous_.swap(cached_);
  cached_.clear();
  fallbacks_ = 0;
}

label ParticleLocator::locate(std::uint64_t id, const point& p) {
  const auto it = previous_.find(id);
  const label c = locate_from(it == previous_.end() ? -1 : it->second, p);
  if (c >= 0) cached_[id] = c;
  return c;
}

bool ParticleLocator::may_touch(const point& p, double radius) const {
  return bounds_.overlaps(p, sqr(radius));
}

bool ParticleLocator::ball_inside(label c, const point& p, double radius) const {
  // The walk computes (x - face centre) . n for x = p + e, |e| <= radius; in exact arithmetic
  // that is at most this distance + radius. The margin (1e-6 of the radius) covers the
  // rounding of both, ~1e-16 of the coordinates.
  const double reach = (1.0 + 1e-6) * radius;
  for (const label f : mesh_.cells()[c])
    if (beyond_face(c, f, p) > -reach) return false;
  return true;
}

// ------------------------------------------------------------------------------- cloud

namespace {

point to_point(const Vector3& a) { return point(a[0], a[1], a[2]); }

// Satellite points of the `divided` model: the inner sphere of half the particle's volume
// (radius r / 2^(1/3)) is the centre point; the outer shell, the other half, is six points on
// the axes at the shell's mid radius, 1/12 of the volume each.
constexpr int kSatellites = 7;
constexpr double kInnerRadiusFraction = 0.79370052598409973738;  // 2^(-1/3)
constexpr double kShellRadiusFraction = 0.5 * (1.0 + kInnerRadiusFraction);
constexpr double kCentreWeight = 0.5, kShellWeight = 0.5 / 6.0;

void satellites(const point& c, double r, point (&pts)[kSatellites], double (&w)[kSatellites]) {
  pts[0] = c;
  w[0] = kCentreWeight;
  const double rs = kShellRadiusFraction * r;
  for (int k = 0; k < 3; ++k) {
    vector e = Zero;
    e[k] = rs;
    pts[1 + 2 * k] = c + e;
    pts[2 + 2 * k] = c - e;
    w[1 + 2 * k] = w[2 + 2 * k] = kShellWeight;
  }
}

volScalarField make_scalar(const fvMesh& mesh, const word& name, const dimensionSet& dims) {
  return volScalarField(IOobject(name, mesh.time().timeName(), mesh, IOobject::NO_READ,
                                 IOobject::NO_WRITE),
                        mesh, dimensionedScalar(dims, Zero), zeroGradientFvPatchScalarField::typeName);
}
volVectorField make_vector(const fvMesh& mesh, const word& name, const dimensionSet& dims) {
  return volVectorField(IOobject(name, mesh.time().timeName(), mesh, IOobject::NO_READ,
                                 IOobject::NO_WRITE),
                        mesh, dimensionedVector(dims, Zero), zeroGradientFvPatchVectorField::typeName);
}

// The field the gas velocity at a particle is interpolated from: the superficial velocity
// eps U of the conserved flux, reconstruct(phi) in the cells; on a boundary face the normal
// part is the flux's, phi_b / |S_f|, the tangential part eps_b U_b where U's condition fixes
// the value (walls, inlets) and otherwise (slip, zeroGradient) the reconstructed value of the
// face's cell, so that the cell U's wiggle does not come back through the boundary points.
// Two reasons for this field:
// - flux, not cell U: next to a bed edge, where eps jumps, the cell U of the PISO correction
//   wiggles odd-even while phi is exact; with the cell U a packed bed had 5-14 % too little
//   Ergun drag (tests/coupling/run_coupled.py ergun);
// - superficial, not interstitial: eps U is continuous across a bed edge (the flux is), the
//   interstitial U_s / eps jumps with eps. Interpolating U_s / eps would spread the jump over
//   the cells on both sides, so the particles in a bed's edge cells would see the free gas'
//   velocity; instead the interpolated eps U is divided by the void fraction of the particle's
//   cell, the same eps the drag law and the gas equation of that cell use.
tmp<volVectorField> superficial_velocity(const surfaceScalarField& phi, const volVectorField& U,
                                         const volScalarField& eps) {
  const fvMesh& mesh = U.mesh();
  tmp<volVectorField> tUs(new volVectorField(
      IOobject("couplingSuperficialU", mesh.time().timeName(), mesh, IOobject::NO_READ,
               IOobject::NO_WRITE),
      mesh, dimVelocity, vectorField(fvc::reconstruct(phi)().primitiveField())));
  volVectorField::Boundary& bf = tUs.ref().boundaryFieldRef();
  forAll(bf, patchi) {
    if (bf[patchi].coupled()) continue;  // processor faces: the neighbour's cells (below)
    const fvPatchVectorField& Ub = U.boundaryField()[patchi];
    const vectorField epsU(Ub.fixesValue() ? vectorField(eps.boundaryField()[patchi] * Ub)
                                           : vectorField(bf[patchi].patchInternalField()));
    const vectorField nf(mesh.boundary()[patchi].nf());
    const scalarField& magSf = mesh.boundary()[patchi].magSf();
    bf[patchi] = epsU + nf * (phi.boundaryField()[patchi] / magSf - (nf & epsU));
  }
  tUs.ref().correctBoundaryConditions();
  return tUs;
}

// What travels between a particle's DEM rank and the processors of its cells: fixed-size
// records, copied bytewise (every rank runs the same build).
struct ParticleMessage {  // DEM rank -> processor (collect)
  std::uint64_t id;
  std::uint32_t index;
  std::uint32_t frozen;
  double x[3], v[3], radius, mass, drag_K, impulse[3];
};
struct ResultMessage {  // processor -> DEM rank (hand_back), for a particle located there
  std::uint32_t index;
  std::uint32_t unused;
  double K, u[3], extra[3], kick[3];
};

template <class Message>
void append(std::string& buffer, const Message& m) {
  buffer.append(reinterpret_cast<const char*>(&m), sizeof m);
}

/// Calls f(message) for each record of `buffer`.
template <class Message, class F>
void for_each_message(const std::string& buffer, F f) {
  if (buffer.size() % sizeof(Message) != 0)
    FatalErrorInFunction << "coupling exchange: a buffer of " << label(buffer.size())
                         << " bytes is not a whole number of records" << exit(FatalError);
  for (std::size_t at = 0; at < buffer.size(); at += sizeof(Message)) {
    Message m;
    std::memcpy(&m, buffer.data() + at, sizeof m);
    f(m);
  }
}

double total_bytes(const std::vector<std::string>& buffers) {
  double bytes = 0;
  for (const std::string& b : buffers) bytes += static_cast<double>(b.size());
  return bytes;
}

vector from(const double (&a)[3]) { return vector(a[0], a[1], a[2]); }
void to(const vector& v, double (&a)[3]) {
  for (int k = 0; k < 3; ++k) a[k] = v[k];
}

}  // namespace

CouplingCloud::CouplingCloud(const fvMesh& mesh, const CouplingSettings& settings, DemBridge& dem)
    : mesh_(mesh), settings_(settings), dem_(dem), locator_(mesh), tets_(mesh),
      processor_bounds_(Pstream::nProcs()),
      A_(make_scalar(mesh, "couplingImplicitCoeff", dimless / dimTime)),
      S_(make_vector(mesh, "couplingMomentumSink", dimVelocity / dimTime)),
      Ustar_(make_vector(mesh, "couplingUstar", dimVelocity)) {
  if (dem_.rank_count() != Pstream::nProcs() || dem_.rank() != Pstream::myProcNo())
    FatalErrorInFunction << "the DEM runs on " << dem_.rank_count() << " rank(s), the gas on "
                         << Pstream::nProcs() << " processor(s): burdenFoam was built without "
                         << "MPI for the DEM (dem/parallel/mpi, CMake found no MPI); rebuild "
                         << "with Open MPI's development files (scripts/setup)"
                         << exit(FatalError);
  // Model B gives the particles no pressure-gradient force (hand_back sends zero).
  dem_.apply_extra_forces(settings_.model == ModelType::A);
  processor_bounds_[Pstream::myProcNo()] = locator_.bounds();
  Pstream::gatherList(processor_bounds_);
  Pstream::scatterList(processor_bounds_);
}

void CouplingCloud::send_particles() {
  const std::size_t n = dem_.size();
  std::vector<std::string> send(static_cast<std::size_t>(Pstream::nProcs()));
  particle_gain_ = Zero;
  double parcels = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ParticleMessage m{};
    m.id = dem_.id(i);
    m.index = static_cast<std::uint32_t>(i);
    m.frozen = dem_.frozen(i) ? 1 : 0;
    const Vector3 x = dem_.position(i), v = dem_.velocity(i), J = dem_.take_drag_impulse(i);
    for (int k = 0; k < 3; ++k) m.x[k] = x[k], m.v[k] = v[k], m.impulse[k] = J[k];
    m.radius = dem_.radius(i);
    m.mass = dem_.mass(i);
    m.drag_K = dem_.drag_K(i);
    particle_gain_ += from(m.impulse);
    // To every processor whose cells the particle may be in (centre) or touch (divided: its
    // satellites, within the radius); none: outside the mesh, counted in collect().
    const point c = from(m.x);
    forAll(processor_bounds_, q) {
      const boundBox& b = processor_bounds_[q];
      const bool reaches = settings_.void_fraction_model == VoidFractionModel::centre
                               ? b.contains(c)
                               : b.overlaps(c, sqr(m.radius));
      if (!reaches) continue;
      append(send[static_cast<std::size_t>(q)], m);
      ++parcels;
    }
  }
  reduce(particle_gain_, sumOp<vector>());
  bytes_sent_ += total_bytes(send);
  parcels_sent_ += parcels;
  own_particles_ += static_cast<double>(n);
  exchanges_ += 1;

  const std::vector<std::string> received = dem_.exchange(send);
  parcels_.clear();
  for (std::size_t r = 0; r < received.size(); ++r)
    for_each_message<ParticleMessage>(received[r], [&](const ParticleMessage& m) {
      Parcel q;
      q.id = m.id;
      q.source = static_cast<int>(r);
      q.index = m.index;
      q.frozen = m.frozen != 0;
      q.position = from(m.x);
      q.velocity = from(m.v);
      q.radius = m.radius;
      q.mass = m.mass;
      q.drag_K = m.drag_K;
      q.impulse = from(m.impulse);
      parcels_.push_back(q);
    });
}

void CouplingCloud::build_void_fraction(volScalarField& voidfraction) {
  scalarField solid(mesh_.nCells(), 0.0);
  const scalarField& V = mesh_.V();
  for (const Parcel& q : parcels_) {
    const double r = q.radius;
    const double vol = 4.0 / 3.0 * constant::mathematical::pi * r * r * r;
    if (settings_.void_fraction_model == VoidFractionModel::centre) {
      if (q.cell >= 0) solid[q.cell] += vol;
      continue;
    }
    if (q.cell < 0 && !locator_.may_touch(q.position, r)) continue;
    point pts[kSatellites];
    double w[kSatellites];
    satellites(q.position, r, pts, w);
    // Most particles are well inside their cell (15-20 mm in 137-316 mm cells): then all
    // seven points are in it, and walking from it for each would only confirm that.
    const bool all_in_cell =
        q.cell >= 0 && locator_.ball_inside(q.cell, q.position, kShellRadiusFraction * r);
    for (int k = 0; k < kSatellites; ++k) {
      const label cell = k == 0 || all_in_cell ? q.cell : locator_.locate_from(q.cell, pts[k]);
      if (cell >= 0) solid[cell] += w[k] * vol;
    }
  }
  scalarField& eps = voidfraction.primitiveFieldRef();  // also stores the old time level
  clamped_ = 0;
  forAll(eps, c) {
    const scalar value = 1.0 - solid[c] / V[c];
    if (value < settings_.min_void_fraction) ++clamped_;
    eps[c] = max(value, settings_.min_void_fraction);
  }
  voidfraction.correctBoundaryConditions();
}

void CouplingCloud::collect(volScalarField& voidfraction, double dt_fluid) {
  send_particles();
  locator_.begin_exchange();
  for (Parcel& q : parcels_) q.cell = locator_.locate(q.id, q.position);

  if (settings_.coupling_on) {
    build_void_fraction(voidfraction);
  } else {
    voidfraction.primitiveFieldRef() = 1.0;
    voidfraction.correctBoundaryConditions();
  }

  // The impulse the DEM recorded is what each particle gained; the gas of its cell loses it,
  // and with implicit yes the K it was given goes into the cell's A.
  const scalarField& V = mesh_.V();
  const double rho = settings_.gas_density_kg_per_m3;
  scalarField& A = A_.primitiveFieldRef();
  vectorField& S = S_.primitiveFieldRef();
  A = 0.0;
  S = Zero;
  gas_loss_ = Zero;
  label located = 0;
  for (const Parcel& q : parcels_) {
    const label c = q.cell;
    if (c < 0) continue;
    ++located;
    gas_loss_ += q.impulse;
    S[c] += q.impulse / (rho * V[c] * dt_fluid);
    if (settings_.implicit) A[c] += q.drag_K / (rho * V[c]);
  }
  reduce(gas_loss_, sumOp<vector>());
  // Particles that no processor located: their impulse is not given to the gas (counted). A
  // particle is located by one processor (a centre exactly on a face between two processors'
  // cells, which both would take, is not guarded against: it would be counted twice).
  const label total = returnReduce(label(dem_.size()), sumOp<label>());
  outside_ = max(label(0), total - returnReduce(located, sumOp<label>()));
  lost_ = particle_gain_ - gas_loss_;
  A_.correctBoundaryConditions();
  S_.correctBoundaryConditions();

  const label fallbacks = returnReduce(locator_.fallback_searches(), sumOp<label>());
  const label clamped = returnReduce(clamped_, sumOp<label>());
  Info << "coupling: " << total << " particles, " << outside_ << " outside the mesh, "
       << fallbacks << " located by search, " << clamped << " cells at minVoidFraction "
       << settings_.min_void_fraction << "; particle momentum gain " << particle_gain_
       << " kg m/s, gas sink " << gas_loss_ << endl;
}

tmp<fvVectorMatrix> CouplingCloud::momentum_source(volVectorField& U) {
  // -A (U - U*) - S, U* the current iterate: implicit for stability, and at convergence only
  // the exact -S remains. (Linearising about the velocity the particles were given instead
  // left the cell U of a bed edge, which differs from the flux-consistent one, in the sink:
  // 8-11 % too little Ergun drag.)
  Ustar_ = U;
  return -fvm::Sp(A_, U) + A_ * Ustar_ - S_;
}

void CouplingCloud::finish_step(const volVectorField& U, double dt_fluid) {
  const double rho = settings_.gas_density_kg_per_m3;
  // The gas equation removed rho V dt (S + A (U - U*)) per cell, U the final velocity of the
  // PIMPLE loop (the diagonal of the last momentum matrix acts on it) and U* the iterate the
  // last matrix was linearised about. The implicit part A (U - U*) is handed to the particles
  // of the cell in proportion to the K each contributed to A, so that each exchange balances;
  // it reaches their DEM ranks with hand_back's results, before the next sub-steps.
  vector kicks = Zero;
  for (Parcel& q : parcels_) {
    q.kick = Zero;
    if (!settings_.implicit || !settings_.coupling_on || q.cell < 0) continue;
    q.kick = q.drag_K * (U[q.cell] - Ustar_[q.cell]) * dt_fluid;
    kicks += q.kick;
    // The velocity the DEM will have once it took the kick (DemBridge::apply_impulse): the
    // drag law's slip in hand_back.
    if (!q.frozen)
      for (int d = 0; d < 3; ++d) q.velocity[d] += q.kick[d] / q.mass;
  }
  reduce(kicks, sumOp<vector>());
  // Both sides from their own sums: per particle (DEM impulses + kicks) and per cell (fields).
  particle_exchange_ = gas_loss_ + kicks;
  const vectorField removed =
      (S_.primitiveField() + A_.primitiveField() * (U.primitiveField() - Ustar_.primitiveField())) *
      mesh_.V() * (rho * dt_fluid);
  gas_exchange_ = gSum(removed);
  const scalar scale = max(mag(particle_exchange_), mag(gas_exchange_));
  balance_error_ = scale > VSMALL ? mag(particle_exchange_ - gas_exchange_) / scale : 0.0;
  Info << "coupling balance: particles gained " << particle_exchange_ << " (implicit part "
       << kicks << "), gas lost " << gas_exchange_ << " kg m/s; relative error "
       << balance_error_ << endl;
}

void CouplingCloud::hand_back(const volVectorField& U, const volScalarField& p, double nu) {
  const double rho = settings_.gas_density_kg_per_m3;
  tmp<volVectorField> tgradp;
  if (settings_.model == ModelType::A) tgradp = fvc::grad(p);
  const volScalarField* eps_field = mesh_.findObject<volScalarField>("voidfraction");
  // Gas velocity at the particle: the superficial velocity of the conserved flux interpolated
  // to the particle's position, divided by the void fraction of its cell (why this field:
  // superficial_velocity). Without a flux (no burdenFoam fields) the cell-centred U itself.
  const surfaceScalarField* phi = mesh_.findObject<surfaceScalarField>("phi");
  const bool from_flux = phi && eps_field;
  tmp<volVectorField> tgas = from_flux ? superficial_velocity(*phi, U, *eps_field)
                                       : tmp<volVectorField>(U);
  // Collective (point values are summed over processors): every processor builds it.
  // cellPoint (the default) by its point values and the cells' tets decomposed once
  // (CellPointTets: OpenFOAM's value to the bit), the other schemes by OpenFOAM's classes.
  autoPtr<interpolation<vector>> gas_at;
  tmp<pointVectorField> gas_points;
  const bool cell_point = settings_.interpolation == "cellPoint";
  if (settings_.coupling_on && cell_point)
    gas_points = volPointInterpolation::New(mesh_).interpolate(
        tgas(), "volPointInterpolate(" + tgas().name() + ')', true);
  else if (settings_.coupling_on)
    gas_at = interpolation<vector>::New(settings_.interpolation, tgas());
  std::vector<std::string> send(static_cast<std::size_t>(Pstream::nProcs()));
  for (Parcel& q : parcels_) {
    q.gas_velocity = Zero;
    q.drag_force = Zero;
    const label c = q.cell;
    if (c < 0 || !settings_.coupling_on) continue;
    const vector u = (cell_point ? tets_.interpolate(tgas(), gas_points(), q.position, c)
                                 : gas_at->interpolate(q.position, c)) /
                     (from_flux ? (*eps_field)[c] : 1.0);
    const double d = 2.0 * q.radius;
    drag::DragInput in;
    in.diameter_m = d;
    in.gas_density_kg_per_m3 = rho;
    in.gas_viscosity_Pa_s = rho * nu;
    in.void_fraction = eps_field ? (*eps_field)[c] : 1.0;
    in.slip_speed_m_per_s = mag(u - q.velocity);
    double K = drag::k_model_a(settings_.drag, in);
    vector extra = Zero;
    if (settings_.model == ModelType::B) {
      K = drag::to_model_b(K, in.void_fraction);
    } else {
      // Model A: the pressure-gradient force -V_p grad p on the particle (p kinematic).
      extra = -constant::mathematical::pi / 6.0 * d * d * d * rho * tgradp()[c];
    }
    q.gas_velocity = u;
    q.drag_force = K * (u - q.velocity);
    ResultMessage m{};
    m.index = q.index;
    m.K = K;
    to(u, m.u);
    to(extra, m.extra);
    to(q.kick, m.kick);
    append(send[static_cast<std::size_t>(q.source)], m);
  }
  bytes_sent_ += total_bytes(send);

  // The DEM side: per own particle the sums of what the processors of its cells sent (one,
  // or none outside the mesh: no drag until it enters).
  const std::vector<std::string> received = dem_.exchange(send);
  const std::size_t n = dem_.size();
  constexpr int kWidth = 11;  // K, u (3), extra force (3), kick (3), how many processors
  std::vector<double> sums(kWidth * n, 0.0);
  for (const std::string& buffer : received)
    for_each_message<ResultMessage>(buffer, [&](const ResultMessage& m) {
      if (m.index >= n)
        FatalErrorInFunction << "coupling exchange: a result for particle " << label(m.index)
                             << " of " << label(n) << exit(FatalError);
      double* b = &sums[kWidth * m.index];
      b[0] += m.K;
      for (int k = 0; k < 3; ++k) b[1 + k] += m.u[k], b[4 + k] += m.extra[k], b[7 + k] += m.kick[k];
      b[10] += 1.0;
    });
  for (std::size_t i = 0; i < n; ++i) {
    const double* b = &sums[kWidth * i];
    if (settings_.implicit) dem_.apply_impulse(i, {b[7], b[8], b[9]});
    // A particle exactly on a processor boundary can be found twice: take the mean.
    const double share = b[10] > 0 ? 1.0 / b[10] : 0.0;
    dem_.set_coupling(i, b[0] * share, {b[1] * share, b[2] * share, b[3] * share},
                      {b[4] * share, b[5] * share, b[6] * share});
  }
}

std::vector<std::pair<std::string, double>> CouplingCloud::exchange_volume() const {
  const double exchanges = max(exchanges_, 1.0);
  const double mine = bytes_sent_ / exchanges;
  const double largest = returnReduce(mine, maxOp<double>());
  const double mean = returnReduce(mine, sumOp<double>()) / Pstream::nProcs();
  const double owned = returnReduce(own_particles_, sumOp<double>());
  const double bytes = returnReduce(bytes_sent_, sumOp<double>());
  const double parcels = returnReduce(parcels_sent_, sumOp<double>());
  return {{"exchanges", exchanges_},
          {"processors", double(Pstream::nProcs())},
          {"bytes_per_exchange_largest_rank", largest},
          {"bytes_per_exchange_mean_rank", mean},
          {"bytes_per_own_particle", owned > 0 ? bytes / owned : 0.0},
          {"parcels_per_own_particle", owned > 0 ? parcels / owned : 0.0},
          {"particle_message_bytes", double(sizeof(ParticleMessage))},
          {"result_message_bytes", double(sizeof(ResultMessage))}};
}

}  // namespace burden::coupling
