#pragma once
// fvSolution `solver roundOffFloored; innerSolver smoothSolver; ...`: any OpenFOAM linear
// solver (the inner one, with its own keys in the same dictionary) with its tolerance floored
// at the round-off of the equation.
//
// Why: OpenFOAM normalises the residual sum |b - A psi| by the size of the problem relative to
// a uniform field, sum |A psi - A avg(psi)| + |b - A avg(psi)|. When psi already solves its
// equation as a (nearly) uniform field, both sums are round-off and the normalised residual
// stays ~1 whatever the solver does: in cases/demo-gas, Uz of the plug flow (2 m/s) before the
// first particle enters the gas mesh ran the full 1000 sweeps at Initial residual = 1.
// A residual whose backward error sum |b - A psi| / sum (|A| |psi| + |b|) (Oettli-Prager: the
// residual against the magnitudes it is the difference of) is below roundOff is round-off, and
// no solver can reduce it. So, with floor = roundOff x sum (|A| |psi| + |b|), a solve
//   - whose initial residual is below that floor is converged: 0 iterations, and the residual
//     printed is normalised by max(normFactor, floor / tolerance), <= tolerance;
//   - otherwise runs the inner solver with tolerance max(tolerance, floor / normFactor).
// Where the field is far from uniform (normFactor >> floor / tolerance) nothing changes.
#include "lduMatrix.H"

namespace burden::coupling {

using Foam::word;  // for OpenFOAM's TypeName

/// Default floor, 1e-14 = 45 machine epsilons of double: above the worst round-off of a row
/// of a hexahedral mesh's matrix (7 terms, ~7 epsilon) and far above the typical (measured in
/// cases/demo-gas: 7e-17 = 0.3 epsilon), still far below any residual that carries physics.
constexpr double kDefaultRoundOff = 1e-14;

class RoundOffFlooredSolver : public Foam::lduMatrix::solver {
 public:
  TypeName("roundOffFloored");

  RoundOffFlooredSolver(const word& fieldName, const Foam::lduMatrix& matrix,
                        const Foam::FieldField<Foam::Field, Foam::scalar>& interfaceBouCoeffs,
                        const Foam::FieldField<Foam::Field, Foam::scalar>& interfaceIntCoeffs,
                        const Foam::lduInterfaceFieldPtrsList& interfaces,
                        const Foam::dictionary& solverControls);

  Foam::solverPerformance solve(Foam::scalarField& psi, const Foam::scalarField& source,
                                const Foam::direction cmpt = 0) const override;

 protected:
  void readControls() override;

 private:
  /// roundOff x sum over cells of (|A| |psi| + |b|), summed over processors.
  Foam::scalar round_off_floor(const Foam::scalarField& psi, const Foam::scalarField& source) const;

  word inner_solver_;  // innerSolver: the OpenFOAM solver that does the work
  Foam::scalar round_off_ = kDefaultRoundOff;  // roundOff
};

}  // namespace burden::coupling
