// OpenFOAM's cellPoint interpolation with each cell's tets decomposed once (cell_point_tets.H).
// Compiled with -ffp-contract=off (cfd_coupling/CMakeLists.txt): the inverse, the products
// and sums below are OpenFOAM's inline operators, and with -march=native the compiler would
// fuse some of them, where the library (built for the x86-64 baseline) rounds each.
#include "cfd_coupling/lib/cell_point_tets.H"

#include "cellPointWeight.H"
#include "polyMeshTetDecomposition.H"

namespace burden::coupling {

using namespace Foam;

namespace {

/// interpolationCellPoint::interpolate(const cellPointWeight&): the cell value and the face
/// triangle's point values by the barycentric weights, summed in its order.
template <class Triangle>
vector weighted(const volVectorField& psi, const pointVectorField& psip, label c,
                const Triangle& tri, const barycentric& w) {
  vector v = psi[c] * w[0];
  v += psip[tri[0]] * w[1];
  v += psip[tri[1]] * w[2];
  v += psip[tri[2]] * w[3];
  return v;
}

}  // namespace

CellPointTets::CellPointTets(const fvMesh& mesh)
    : mesh_(mesh),
      first_(static_cast<std::size_t>(mesh.nCells()), -1),
      count_(static_cast<std::size_t>(mesh.nCells()), 0) {
  (void)mesh.tetBasePtIs();  // collective when first made: on every processor, here
}

const CellPointTets::Tet* CellPointTets::tets_of(label c, label& n) {
  const std::size_t ci = static_cast<std::size_t>(c);
  if (first_[ci] < 0) {
    first_[ci] = static_cast<label>(tets_.size());
    const pointField& points = mesh_.points();
    const point& centre = mesh_.cellCentres()[c];
    for (const tetIndices& tetIs : polyMeshTetDecomposition::cellTetIndices(mesh_, c)) {
      const triFace tri = tetIs.faceTriIs(mesh_);
      // tetrahedron::pointToBarycentric of tetPointRef(centre, b, c, d), up to the point.
      const point& d = points[tri[2]];
      const vector e0(centre - d), e1(points[tri[0]] - d), e2(points[tri[1]] - d);
      const tensor t(e0.x(), e1.x(), e2.x(), e0.y(), e1.y(), e2.y(), e0.z(), e1.z(), e2.z());
      Tet tet;
      tet.det = det(t);
      tet.inverse = Foam::mag(tet.det) < SMALL ? tensor::zero : inv(t, tet.det);
      tet.d = d;
      for (int k = 0; k < 3; ++k) tet.points[k] = tri[k];
      tets_.push_back(tet);
    }
    count_[ci] = static_cast<label>(tets_.size()) - first_[ci];
  }
  n = count_[ci];
  return tets_.data() + first_[ci];
}

vector CellPointTets::interpolate(const volVectorField& psi, const pointVectorField& psip,
                                  const point& p, label c) {
  label n = 0;
  const Tet* tets = tets_of(c, n);
  const scalar volume = mesh_.cellVolumes()[c];
  const scalar tol = cellPointWeight::tol;
  for (label k = 0; k < n; ++k) {
    const Tet& tet = tets[k];
    // A degenerate tet's coordinates are 1/4 each (pointToBarycentric), taken when
    // |det| / V passes the test below, as findTetrahedron takes them.
    barycentric w(0.25, 0.25, 0.25, 0.25);
    if (Foam::mag(tet.det) >= SMALL) {
      const vector res = tet.inverse & (p - tet.d);
      w = barycentric(res.x(), res.y(), res.z(), 1 - cmptSum(res));
    }
    if (!(Foam::mag(tet.det / volume) > tol)) continue;
    if (w[0] + tol > 0 && w[1] + tol > 0 && w[2] + tol > 0 && w[0] + w[1] + w[2] < 1 + tol)
      return weighted(psi, psip, c, tet.points, w);
  }
  // No tet holds the point: OpenFOAM's search again, and its nearest tet.
  const cellPointWeight cpw(mesh_, p, c);
  return weighted(psi, psip, c, cpw.faceVertices(), cpw.weights());
}

}  // namespace burden::coupling
