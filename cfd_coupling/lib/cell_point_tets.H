#pragma once
// OpenFOAM's cellPoint interpolation (interpolationCellPoint, cellPointWeight) of a vector
// field at a point in a known cell, with each cell's tetrahedra decomposed once instead of at
// every call. cellPointWeight::findTetrahedron builds the cell's tet list (an allocation)
// and, tet by tet in that list's order, the 3 x 3 system of the point's barycentric
// coordinates, until a tet holds the point; that search was most of the coupled demo's
// gas_to_particles (issue 11). Here the inverse of each tet's system is kept per cell, built
// the first time a particle is in the cell, and the same tets are tried in the same order with
// the same arithmetic (its file is compiled without fused multiply-adds, as OpenFOAM's library
// is), so the value is OpenFOAM's to the bit (tests/coupling/test_gas_interpolation.C checks
// that). A point that no tet holds (outside the cell by more than the tolerance) goes to
// cellPointWeight itself, whose nearest-tet fallback this does not repeat.
#include <vector>

#include "fvMesh.H"
#include "pointFields.H"
#include "volFields.H"

namespace burden::coupling {

class CellPointTets {
 public:
  explicit CellPointTets(const Foam::fvMesh& mesh);

  /// The field at `p` in cell `c` from its cell values `psi` and point values `psip`
  /// (volPointInterpolation): interpolationCellPoint<vector>(psi).interpolate(p, c).
  Foam::vector interpolate(const Foam::volVectorField& psi, const Foam::pointVectorField& psip,
                           const Foam::point& p, Foam::label c);

 private:
  /// One tet of a cell: the cell centre a and the face triangle's points b, c, d; the point's
  /// barycentric coordinates are inverse & (x - d) (tetrahedron::pointToBarycentric).
  struct Tet {
    Foam::tensor inverse;
    Foam::point d;
    Foam::scalar det;  // of the system, as pointToBarycentric returns it
    Foam::label points[3];
  };
  /// The tets of cell `c` in cellTetIndices' order, built on first use (~2.8 kB a hex cell;
  /// only the cells particles reach are built; burdenFoam's mesh does not move).
  const Tet* tets_of(Foam::label c, Foam::label& n);

  const Foam::fvMesh& mesh_;
  std::vector<Foam::label> first_;  // per cell: its first tet in tets_, -1 until built
  std::vector<Foam::label> count_;
  std::vector<Tet> tets_;
};

}  // namespace burden::coupling
