// The gas velocity CouplingCloud hands to the drag, against an analytic linear field (issue
// 11); driven by tests/coupling/run_coupled.py interpolation, which makes the meshes. Run in
// a case folder with a mesh, case.toml and constant/couplingProperties: it places two frozen
// particles off the centre of every cell (convex combinations of the centre and two of the
// cell's points), sets the interstitial U = U0 + G x in the cells and on the boundary faces
// (fixed values), phi = eps U . S_f (exact for a linear field on planar faces) and a uniform
// eps, runs one exchange (collect, hand_back) per interpolation scheme and checks the velocity
// at each particle:
//   cellPoint  U0 + G x_p within -cellPointTolerance (relative to |U0 + G x_p|) at the
//              particles of cells whose points have exact point values: not on an edge or
//              corner of the boundary (there OpenFOAM's inverse-distance point value is a mean
//              of face values around the edge, docs/coupling.md); a second exchange with
//              another field and eps = 0.6 as well (the point values follow the field);
//              cellPointFace to the same tolerance;
//   cell       the cell-centre value U0 + G x_c within 1e-12 (the behaviour before issue 11),
//              which misses U0 + G x_p by more than 1e-3.
// and CellPointTets, the cellPoint path hand_back takes, against OpenFOAM's interpolationCellPoint
// to the bit (cell_point_tets_differ).
// Every check is printed as PASS/FAIL; exit status 1 when one fails.
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <memory>
#include <string>

#include "fvCFD.H"
#include "fixedValueFvPatchFields.H"
#include "zeroGradientFvPatchFields.H"
#include "interpolation.H"
#include "volPointInterpolation.H"
#include "cfd_coupling/lib/cell_point_tets.H"
#include "cfd_coupling/lib/coupling_cloud.H"

namespace {

using namespace Foam;
using burden::coupling::CouplingCloud;
using burden::coupling::CouplingSettings;
using burden::coupling::DemBridge;

struct LinearField {
  vector U0;
  tensor G;  // velocity gradient: U_i = U0_i + G_ij x_j
  vector at(const point& x) const { return U0 + (G & x); }
};

int failures = 0;

void check(bool ok, const std::string& what) {
  Info << (ok ? "PASS " : "FAIL ") << what.c_str() << endl;
  if (!ok) ++failures;
}

std::string sci(double x) {
  char s[32];
  std::snprintf(s, sizeof s, "%.2e", x);
  return s;
}

// Two particles per cell, written as the placement file the DEM bridge reads.
void write_particles(const fvMesh& mesh, const fileName& path) {
  std::ofstream out(path);
  out.precision(17);
  const labelListList& cell_points = mesh.cellPoints();
  const pointField& pts = mesh.points();
  forAll(cell_points, c) {
    const labelList& cp = cell_points[c];
    const label n = cp.size();
    const point& C = mesh.C()[c];
    const point places[2] = {0.30 * C + 0.45 * pts[cp[c % n]] + 0.25 * pts[cp[(c + 3) % n]],
                             0.20 * C + 0.50 * pts[cp[(c + 5) % n]] + 0.30 * pts[cp[(c + 1) % n]]};
    for (const point& x : places) {
      out << "[[particles]]\nposition_m = [" << x.x() << ", " << x.y() << ", " << x.z()
          << "]\nvelocity_m_per_s = [0.0, 0.0, 0.0]\ndiameter_m = 1e-3\nmaterial = \"solid\"\n"
          << "frozen = true\n\n";
    }
  }
}

// Cells with a point on an edge or corner of the boundary (its boundary faces not coplanar).
boolList touches_boundary_edge(const fvMesh& mesh) {
  const label n_internal = mesh.nInternalFaces();
  boolList on_edge(mesh.nPoints(), false);
  const labelListList& point_faces = mesh.pointFaces();
  forAll(point_faces, pointi) {
    vector first = Zero;
    for (const label f : point_faces[pointi]) {
      if (f < n_internal) continue;
      const label patchi = mesh.boundaryMesh().whichPatch(f);
      if (mesh.boundaryMesh()[patchi].coupled()) continue;
      const vector nf = mesh.faceAreas()[f] / mag(mesh.faceAreas()[f]);
      if (mag(first) == 0) {
        first = nf;
      } else if ((first & nf) < 1 - 1e-9) {
        on_edge[pointi] = true;
      }
    }
  }
  boolList cell_on_edge(mesh.nCells(), false);
  forAll(cell_on_edge, c) {
    for (const label pointi : mesh.cellPoints()[c]) cell_on_edge[c] = cell_on_edge[c] || on_edge[pointi];
  }
  return cell_on_edge;
}

// U (cells, boundary faces), phi = eps U . S_f and eps as burdenFoam holds them.
void set_gas(const LinearField& field, double eps, volVectorField& U, surfaceScalarField& phi,
             volScalarField& voidfraction) {
  const fvMesh& mesh = U.mesh();
  U.primitiveFieldRef() = field.U0 + (field.G & mesh.C().primitiveField());
  phi.primitiveFieldRef() =
      eps * ((field.U0 + (field.G & mesh.Cf().primitiveField())) & mesh.Sf().primitiveField());
  forAll(mesh.boundary(), patchi) {
    const vectorField Ub(field.U0 + (field.G & mesh.Cf().boundaryField()[patchi]));
    U.boundaryFieldRef()[patchi] == Ub;
    phi.boundaryFieldRef()[patchi] == eps * (Ub & mesh.Sf().boundaryField()[patchi]);
  }
  voidfraction.primitiveFieldRef() = eps;
  voidfraction.correctBoundaryConditions();
}

struct Errors {
  double exact_cells = 0;  // max relative error at particles of cells off the boundary edges
  double edge_cells = 0;   // the same at the others
  label n_exact = 0, n_edge = 0;
};

// One exchange with `scheme` (after one with `before` if given); relative error of each
// particle's gas velocity against `expected(position, cell)`.
template <class Expected>
Errors exchange(const fvMesh& mesh, CouplingSettings settings, const word& scheme,
                DemBridge& dem, const LinearField& field, double eps, volVectorField& U,
                surfaceScalarField& phi, volScalarField& voidfraction, const volScalarField& p,
                const boolList& edge_cell, Expected expected,
                const LinearField* before = nullptr) {
  settings.interpolation = scheme;
  CouplingCloud cloud(mesh, settings, dem);
  if (before) {  // an earlier exchange with another field, as in burdenFoam's time loop
    cloud.collect(voidfraction, 1e-3);
    set_gas(*before, 1.0, U, phi, voidfraction);
    cloud.hand_back(U, p, 1.5e-5);
  }
  cloud.collect(voidfraction, 1e-3);
  set_gas(field, eps, U, phi, voidfraction);  // after collect: it builds eps from the particles
  cloud.hand_back(U, p, 1.5e-5);
  Errors e;
  for (const CouplingCloud::Parcel& q : cloud.parcels()) {
    const label c = q.cell;
    if (c < 0) continue;
    const vector want = expected(q.position, c);
    const double err = mag(q.gas_velocity - want) / mag(want);
    if (edge_cell[c]) {
      e.edge_cells = max(e.edge_cells, err);
      ++e.n_edge;
    } else {
      e.exact_cells = max(e.exact_cells, err);
      ++e.n_exact;
    }
  }
  Info << scheme << ": max relative error " << e.exact_cells << " at " << e.n_exact
       << " particles off the boundary edges, " << e.edge_cells << " at " << e.n_edge
       << " in cells on an edge" << endl;
  return e;
}

// CellPointTets (what hand_back uses for cellPoint) against OpenFOAM's interpolationCellPoint,
// to the bit, on a field that is not linear (so that a wrong tet or weight shows): near each
// point of every cell, at the cell's face centres and points (on faces the cell's tets
// share), and outside the cell, where no tet holds the point and OpenFOAM's nearest-tet
// fallback answers. OpenFOAM's through its run-time table (a virtual call into the library,
// compiled as the library is). Returns how many of `compared` differ.
label cell_point_tets_differ(const fvMesh& mesh, label& compared) {
  volVectorField W(IOobject("W", mesh.time().timeName(), mesh), mesh,
                   dimensionedVector(dimVelocity, Zero), zeroGradientFvPatchVectorField::typeName);
  forAll(W, c) {
    const point& x = mesh.C()[c];
    W[c] = vector(std::sin(7 * x.x()) + x.y() * x.z(), std::cos(5 * x.y()) * x.x(),
                  std::exp(x.z()) - x.x() * x.y());
  }
  W.correctBoundaryConditions();
  const autoPtr<interpolation<vector>> openfoam = interpolation<vector>::New("cellPoint", W);
  const tmp<pointVectorField> Wp =
      volPointInterpolation::New(mesh).interpolate(W, "volPointInterpolate(W)", true);
  burden::coupling::CellPointTets tets(mesh);
  label differ = 0;
  compared = 0;
  const auto compare = [&](const point& x, label c) {
    ++compared;
    if (tets.interpolate(W, Wp(), x, c) != openfoam->interpolate(x, c)) ++differ;
  };
  forAll(mesh.cells(), c) {
    const point& C = mesh.C()[c];
    for (const label pointi : mesh.cellPoints()[c]) {
      const point& x = mesh.points()[pointi];
      compare(C + 0.9 * (x - C), c);
      compare(C + 0.37 * (x - C), c);
      compare(x, c);
      compare(C + 1.2 * (x - C), c);  // outside the cell
    }
    for (const label f : mesh.cells()[c]) compare(mesh.faceCentres()[f], c);
  }
  return differ;
}

}  // namespace

int main(int argc, char* argv[]) {
  argList::addNote("Checks the gas velocity at particles against a linear field (issue 11).");
  argList::addOption("cellPointTolerance", "scalar",
                     "cellPoint's relative tolerance off the boundary edges (default 1e-10)");
#include "setRootCase.H"
#include "createTime.H"
#include "createMesh.H"
  const double tolerance = args.getOrDefault<scalar>("cellPointTolerance", 1e-10);

  IOdictionary dict(IOobject("couplingProperties", runTime.constant(), mesh, IOobject::MUST_READ,
                             IOobject::NO_WRITE));
  const CouplingSettings settings = CouplingSettings::read(dict);
  write_particles(mesh, runTime.globalPath() / "particles.toml");
  std::unique_ptr<DemBridge> dem;
  try {
    dem = DemBridge::from_case_file(runTime.globalPath() / settings.dem_case, {},
                                    runTime.globalPath() / "particles.toml");
  } catch (const std::exception& e) {
    FatalErrorInFunction << e.what() << exit(FatalError);
  }
  check(label(dem->size()) == 2 * mesh.nCells(), "two particles per cell placed");

  const auto make = [&](const word& name) {
    return IOobject(name, runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE);
  };
  // Fixed values on the boundary (as walls and inlets): the linear field there.
  volVectorField U(make("U"), mesh, dimensionedVector(dimVelocity, Zero),
                   fixedValueFvPatchVectorField::typeName);
  surfaceScalarField phi(make("phi"), mesh, dimensionedScalar(dimVelocity * dimArea, Zero));
  volScalarField voidfraction(make("voidfraction"), mesh, dimensionedScalar("one", dimless, 1.0),
                              zeroGradientFvPatchScalarField::typeName);
  const volScalarField p(make("p"), mesh, dimensionedScalar(dimVelocity * dimVelocity, Zero));
  const boolList edge_cell = touches_boundary_edge(mesh);

  // |U| >= 1 m/s over the mesh (<= 0.2 m each way) and a full, non-symmetric gradient.
  const LinearField field{vector(1.5, -0.8, 2.0),
                          tensor(3.0, -1.0, 2.0, 0.5, 4.0, -2.5, -1.5, 1.0, 2.5)};
  const LinearField other{vector(-2.0, 1.0, 0.5), tensor(-1.0, 2.0, 0.0, 3.0, -0.5, 1.5, 0.0,
                                                         -2.0, 1.0)};
  const auto at_particle = [&](const LinearField& f) {
    return [f](const point& x, label) { return f.at(x); };
  };
  const auto at_centre = [&](const point&, label c) { return field.at(mesh.C()[c]); };

  const Errors cell = exchange(mesh, settings, "cell", *dem, field, 1.0, U, phi, voidfraction, p,
                               edge_cell, at_centre);
  check(cell.n_exact + cell.n_edge == 2 * mesh.nCells(), "every particle located");
  check(max(cell.exact_cells, cell.edge_cells) < 1e-12,
        "cell: the cell-centre value U0 + G x_c (" + sci(max(cell.exact_cells, cell.edge_cells)) +
            ")");
  const Errors cell_vs_particle = exchange(mesh, settings, "cell", *dem, field, 1.0, U, phi,
                                           voidfraction, p, edge_cell, at_particle(field));
  check(cell_vs_particle.exact_cells > 1e-3,
        "cell misses U0 + G x_p (the old behaviour fails the cellPoint check: " +
            sci(cell_vs_particle.exact_cells) + ")");

  const Errors cp = exchange(mesh, settings, "cellPoint", *dem, field, 1.0, U, phi, voidfraction,
                             p, edge_cell, at_particle(field));
  check(cp.n_exact > 0 && cp.exact_cells < tolerance,
        "cellPoint: U0 + G x_p off the boundary edges (" + sci(cp.exact_cells) + " < " +
            sci(tolerance) + ")");
  const Errors cp2 = exchange(mesh, settings, "cellPoint", *dem, other, 0.6, U, phi, voidfraction,
                              p, edge_cell, at_particle(other), &field);
  check(cp2.exact_cells < tolerance,
        "cellPoint, second exchange, another field, eps = 0.6: its value at x_p (" +
            sci(cp2.exact_cells) + ")");
  const Errors cpf = exchange(mesh, settings, "cellPointFace", *dem, field, 1.0, U, phi,
                              voidfraction, p, edge_cell, at_particle(field));
  check(cpf.exact_cells < tolerance,
        "cellPointFace: U0 + G x_p off the boundary edges (" + sci(cpf.exact_cells) + ")");

  label compared = 0;
  const label differ = cell_point_tets_differ(mesh, compared);
  check(compared > 0 && differ == 0,
        "CellPointTets: OpenFOAM's cellPoint value to the bit at " + std::to_string(compared) +
            " points inside, on and outside their cells (" + std::to_string(differ) + " differ)");

  // Not through main's return: argList's destructor ends the program with status 0.
  if (failures) FatalErrorInFunction << failures << " check(s) failed" << exit(FatalError);
  Info << "all checks passed" << endl;
  return 0;
}
