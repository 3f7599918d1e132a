// The round-off floored linear solver (round_off_floored_solver.H). Compiled into burdenFoam
// itself, not into a static library: it enters OpenFOAM's solver tables through the static
// objects below, which a linker drops from an archive when nothing else refers to them.
#include "cfd_coupling/lib/round_off_floored_solver.H"

namespace burden::coupling {

using namespace Foam;

defineTypeNameAndDebug(RoundOffFlooredSolver, 0);

namespace {
// The momentum matrix is asymmetric (convection), the pressure matrix symmetric.
lduMatrix::solver::addsymMatrixConstructorToTable<RoundOffFlooredSolver> add_symmetric;
lduMatrix::solver::addasymMatrixConstructorToTable<RoundOffFlooredSolver> add_asymmetric;
}  // namespace

RoundOffFlooredSolver::RoundOffFlooredSolver(const word& fieldName, const lduMatrix& matrix,
                                             const FieldField<Field, scalar>& interfaceBouCoeffs,
                                             const FieldField<Field, scalar>& interfaceIntCoeffs,
                                             const lduInterfaceFieldPtrsList& interfaces,
                                             const dictionary& solverControls)
    : lduMatrix::solver(fieldName, matrix, interfaceBouCoeffs, interfaceIntCoeffs, interfaces,
                        solverControls) {
  readControls();  // the base constructor ran only its own
}

void RoundOffFlooredSolver::readControls() {
  lduMatrix::solver::readControls();
  inner_solver_ = controlDict_.get<word>("innerSolver");
  if (inner_solver_ == typeName)
    FatalIOErrorInFunction(controlDict_)
        << "innerSolver " << inner_solver_ << " for " << fieldName_
        << ": name the OpenFOAM solver that does the work (smoothSolver, PBiCGStab, GAMG, ...)"
        << exit(FatalIOError);
  round_off_ = controlDict_.lookupOrDefault<scalar>("roundOff", kDefaultRoundOff);
  if (!(round_off_ >= 0 && round_off_ < 1))
    FatalIOErrorInFunction(controlDict_)
        << "roundOff " << round_off_ << " for " << fieldName_
        << ": expected a small fraction such as " << kDefaultRoundOff << exit(FatalIOError);
}

scalar RoundOffFlooredSolver::round_off_floor(const scalarField& psi,
                                              const scalarField& source) const {
  // |A| |psi| row by row: the diagonal, the two off-diagonals of every internal face, and the
  // processor (coupled) faces with the cell's own |psi| standing in for the neighbour's.
  scalarField magnitude(mag(matrix_.diag()) * mag(psi) + mag(source));
  const labelUList& lower = matrix_.lduAddr().lowerAddr();
  const labelUList& upper = matrix_.lduAddr().upperAddr();
  const scalarField& lowerCoeffs = matrix_.lower();
  const scalarField& upperCoeffs = matrix_.upper();
  forAll(lower, face) {
    magnitude[upper[face]] += mag(lowerCoeffs[face]) * mag(psi[lower[face]]);
    magnitude[lower[face]] += mag(upperCoeffs[face]) * mag(psi[upper[face]]);
  }
  forAll(interfaces_, patch) {
    if (!interfaces_.set(patch)) continue;
    const labelUList& cells = interfaces_[patch].interface().faceCells();
    const scalarField& coeffs = interfaceBouCoeffs_[patch];
    forAll(cells, face) magnitude[cells[face]] += mag(coeffs[face]) * mag(psi[cells[face]]);
  }
  return round_off_ * gSum(magnitude, matrix_.mesh().comm());
}

solverPerformance RoundOffFlooredSolver::solve(scalarField& psi, const scalarField& source,
                                               const direction cmpt) const {
  // The initial residual and OpenFOAM's normalisation, as the inner solver computes them.
  solveScalarField Apsi(psi.size());
  solveScalarField work(psi.size());
  matrix_.Amul(Apsi, psi, interfaceBouCoeffs_, interfaces_, cmpt);
  const scalar norm = normFactor(psi, source, Apsi, work);
  const scalar residual = gSumMag((source - Apsi)(), matrix_.mesh().comm());
  const scalar floor = round_off_floor(psi, source);
  if (lduMatrix::debug >= 2)
    Info.masterStream(matrix_.mesh().comm())
        << "   Normalisation factor = " << norm << ", round-off floor = " << floor
        << ", initial residual sum = " << residual << endl;

  if (minIter_ <= 0 && residual < floor) {
    // Already solved to round-off.
    solverPerformance performance(typeName, fieldName_);
    performance.initialResidual() = residual / max(norm, floor / max(tolerance_, VSMALL));
    performance.finalResidual() = performance.initialResidual();
    performance.checkConvergence(tolerance_, relTol_);
    return performance;
  }
  dictionary innerControls(controlDict_);
  innerControls.set("solver", inner_solver_);
  if (floor > tolerance_ * norm) innerControls.set("tolerance", floor / norm);
  return lduMatrix::solver::New(fieldName_, matrix_, interfaceBouCoeffs_, interfaceIntCoeffs_,
                                interfaces_, innerControls)
      ->solve(psi, source, cmpt);
}

}  // namespace burden::coupling
