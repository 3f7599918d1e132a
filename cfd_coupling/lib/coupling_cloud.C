// One translation unit for the OpenFOAM side of the coupling (settings, locator, exchange):
// each OpenFOAM TU costs 15-25 s and 0.5 GB to compile.
#include "cfd_coupling/lib/coupling_cloud.H"

#include <cmath>
#include <stdexcept>

#include "fvcReconstruct.H"
#include "interpolation.H"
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

label ParticleLocator::walk(label start, const point& p) const {
  label c = start;
  const labelUList& own = mesh_.faceOwner();
  const labelUList& nei = mesh_.faceNeighbour();
  for (label step = 0; step < kMaxWalkSteps; ++step) {
    // Leave through the face the point lies furthest beyond (outward normal distance).
    label exit_face = -1;
    scalar furthest = 0;
    for (const label f : mesh_.cells()[c]) {
      vector n = mesh_.faceAreas()[f] / mag(mesh_.faceAreas()[f]);
      if (own[f] != c) n = -n;
      const scalar dist = (p - mesh_.faceCentres()[f]) & n;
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

label ParticleLocator::locate(std::uint64_t id, const point& p) {
  const auto it = cached_.find(id);
  const label c = locate_from(it == cached_.end() ? -1 : it->second, p);
  if (c >= 0) {
    cached_[id] = c;
  } else if (it != cached_.end()) {
    cached_.erase(it);
  }
  return c;
}

bool ParticleLocator::may_touch(const point& p, double radius) const {
  return bounds_.overlaps(p, sqr(radius));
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

}  // namespace

CouplingCloud::CouplingCloud(const fvMesh& mesh, const CouplingSettings& settings, DemBridge& dem)
    : mesh_(mesh), settings_(settings), dem_(dem), locator_(mesh),
      A_(make_scalar(mesh, "couplingImplicitCoeff", dimless / dimTime)),
      S_(make_vector(mesh, "couplingMomentumSink", dimVelocity / dimTime)),
      Ustar_(make_vector(mesh, "couplingUstar", dimVelocity)) {}

void CouplingCloud::build_void_fraction(volScalarField& voidfraction) {
  scalarField solid(mesh_.nCells(), 0.0);
  const scalarField& V = mesh_.V();
  for (std::size_t i = 0; i < dem_.size(); ++i) {
    const double r = dem_.radius(i);
    const double vol = 4.0 / 3.0 * constant::mathematical::pi * r * r * r;
    if (settings_.void_fraction_model == VoidFractionModel::centre) {
      if (cell_[i] >= 0) solid[cell_[i]] += vol;
      continue;
    }
    const point c = to_point(dem_.position(i));
    if (cell_[i] < 0 && !locator_.may_touch(c, r)) continue;
    point pts[kSatellites];
    double w[kSatellites];
    satellites(c, r, pts, w);
    for (int k = 0; k < kSatellites; ++k) {
      const label cell = k == 0 ? cell_[i] : locator_.locate_from(cell_[i], pts[k]);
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
  const std::size_t n = dem_.size();
  cell_.assign(n, -1);
  locator_.reset_counters();
  for (std::size_t i = 0; i < n; ++i) cell_[i] = locator_.locate(dem_.id(i), to_point(dem_.position(i)));

  if (settings_.coupling_on) {
    build_void_fraction(voidfraction);
  } else {
    voidfraction.primitiveFieldRef() = 1.0;
    voidfraction.correctBoundaryConditions();
  }

  // The impulse the DEM recorded is what each particle gained; the gas of its cell loses it.
  const scalarField& V = mesh_.V();
  const double rho = settings_.gas_density_kg_per_m3;
  scalarField& A = A_.primitiveFieldRef();
  vectorField& S = S_.primitiveFieldRef();
  A = 0.0;
  S = Zero;
  particle_gain_ = Zero;
  gas_loss_ = Zero;
  lost_ = Zero;
  label here = 0;
  scalarList found(label(n), 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const vector impulse = to_point(dem_.take_drag_impulse(i));
    particle_gain_ += impulse;  // the same on every processor (replicated DEM)
    const label c = cell_[i];
    if (c < 0) continue;
    found[i] = 1.0;
    ++here;
    gas_loss_ += impulse;
    S[c] += impulse / (rho * V[c] * dt_fluid);
    const auto k = k_used_.find(dem_.id(i));
    if (settings_.implicit && k != k_used_.end()) A[c] += k->second / (rho * V[c]);
  }
  reduce(gas_loss_, sumOp<vector>());
  // Particles that no processor holds: their impulse is not given to the gas (counted).
  Pstream::listCombineGather(found, plusEqOp<double>());
  Pstream::listCombineScatter(found);
  outside_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (found[i] == 0.0) ++outside_;
  }
  lost_ = particle_gain_ - gas_loss_;
  A_.correctBoundaryConditions();
  S_.correctBoundaryConditions();

  const label fallbacks = returnReduce(locator_.fallback_searches(), sumOp<label>());
  const label clamped = returnReduce(clamped_, sumOp<label>());
  Info << "coupling: " << n << " particles, " << outside_ << " outside the mesh, " << fallbacks
       << " located by search, " << clamped << " cells at minVoidFraction "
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
  const std::size_t n = dem_.size();
  const double rho = settings_.gas_density_kg_per_m3;
  // The gas equation removed rho V dt (S + A (U - U*)) per cell, U the final velocity of the
  // PIMPLE loop (the diagonal of the last momentum matrix acts on it) and U* the iterate the
  // last matrix was linearised about. The implicit part A (U - U*) is handed to the particles
  // of the cell in proportion to the K each contributed to A, so that each exchange balances.
  scalarList buf(label(3 * n), 0.0);
  if (settings_.implicit && settings_.coupling_on) {
    for (std::size_t i = 0; i < n; ++i) {
      const label c = cell_[i];
      const auto k = k_used_.find(dem_.id(i));
      if (c < 0 || k == k_used_.end()) continue;
      const vector kick = k->second * (U[c] - Ustar_[c]) * dt_fluid;
      for (int d = 0; d < 3; ++d) buf[label(3 * i) + d] = kick[d];
    }
    Pstream::listCombineGather(buf, plusEqOp<double>());
    Pstream::listCombineScatter(buf);
  }
  vector kicks = Zero;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3 kick{buf[label(3 * i)], buf[label(3 * i) + 1], buf[label(3 * i) + 2]};
    kicks += vector(kick[0], kick[1], kick[2]);
    if (settings_.implicit) dem_.apply_impulse(i, kick);
  }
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
  const std::size_t n = dem_.size();
  // Per particle: K, u (3), extra force (3), and how many processors computed it.
  constexpr int kWidth = 8;
  scalarList buf(label(kWidth * n), 0.0);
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
  autoPtr<interpolation<vector>> gas_at;
  if (settings_.coupling_on) gas_at = interpolation<vector>::New(settings_.interpolation, tgas());
  for (std::size_t i = 0; i < n; ++i) {
    const label c = cell_[i];
    if (c < 0 || !settings_.coupling_on) continue;
    const vector u = gas_at->interpolate(to_point(dem_.position(i)), c) /
                     (from_flux ? (*eps_field)[c] : 1.0);
    const vector v = to_point(dem_.velocity(i));
    const double d = 2.0 * dem_.radius(i);
    drag::DragInput in;
    in.diameter_m = d;
    in.gas_density_kg_per_m3 = rho;
    in.gas_viscosity_Pa_s = rho * nu;
    in.void_fraction = eps_field ? (*eps_field)[c] : 1.0;
    in.slip_speed_m_per_s = mag(u - v);
    double K = drag::k_model_a(settings_.drag, in);
    vector extra = Zero;
    if (settings_.model == ModelType::B) {
      K = drag::to_model_b(K, in.void_fraction);
    } else {
      // Model A: the pressure-gradient force -V_p grad p on the particle (p kinematic).
      extra = -constant::mathematical::pi / 6.0 * d * d * d * rho * tgradp()[c];
    }
    scalar* b = &buf[label(kWidth * i)];
    b[0] = K;
    for (int k = 0; k < 3; ++k) b[1 + k] = u[k], b[4 + k] = extra[k];
    b[7] = 1.0;
  }
  Pstream::listCombineGather(buf, plusEqOp<double>());
  Pstream::listCombineScatter(buf);
  drag_force_.assign(n, Zero);
  gas_velocity_.assign(n, Zero);
  k_used_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const scalar* b = &buf[label(kWidth * i)];
    // A particle exactly on a processor boundary can be found twice: take the mean.
    const double share = b[7] > 0 ? 1.0 / b[7] : 0.0;
    const double K = b[0] * share;
    const Vector3 u{b[1] * share, b[2] * share, b[3] * share};
    const Vector3 extra{b[4] * share, b[5] * share, b[6] * share};
    dem_.set_coupling(i, K, u, extra);
    k_used_[dem_.id(i)] = K;
    gas_velocity_[i] = to_point(u);
    drag_force_[i] = K * (gas_velocity_[i] - to_point(dem_.velocity(i)));
  }
}

}  // namespace burden::coupling
