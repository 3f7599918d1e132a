// The contact sub-models of dem/contact/contact_models.hpp called directly:
//  - eq. (6)'s contact radius b = (3 F_n R* / (4 E*_phys))^(1/3) under a reduced modulus, for
//    the linear (eq. (4)) and the Hertz normal model, independent of the stiffness; unchanged
//    (sqrt(R* δ)) without a reduced modulus; the pair table's E*_phys from the materials;
//  - an attractive normal force (the damped end of a contact) caps the Coulomb slider of
//    eq. (5) and eq. (6)'s torque at max(F_n, 0) = 0.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "dem/contact/contact_models.hpp"
#include "dem/simulation/pair_table.hpp"
#include "test_support.hpp"

using namespace burden::dem;
using namespace burden::dem::contact;
namespace support = burden::dem::testing;

namespace {

constexpr double kR = 0.005;       // R* [m]
constexpr double kM = 1e-3;        // m* [kg]
constexpr double kEPhys = 1.87e9;  // E*_phys [Pa]
constexpr double kRelTol = 1e-12;

double expected_b(double F) { return std::cbrt(3.0 * F * kR / (4.0 * kEPhys)); }

PairParams reduced_pair() {
  PairParams p;
  p.k_n = 2e4;
  p.damping_ratio = 0.3;
  p.beta = -0.36;
  p.E_eff = 5.3e6;  // the softened stiffness modulus
  p.G_eff = 2.1e6;
  p.friction = 0.5;
  p.rolling_E_eff_Pa = kEPhys;
  return p;
}

TEST(ContactEq6Radius, LinearNormalUsesThePhysicalModulus) {
  const PairParams p = reduced_pair();
  const double overlap = 1e-4, v_n = -0.2;  // approaching: the dashpot adds to the spring
  const NormalResult nr = LinearNormal::eval(p, overlap, v_n, kM, kR);
  ASSERT_GT(nr.force, p.k_n * overlap);
  EXPECT_NEAR(nr.rolling_contact_radius, expected_b(nr.force), kRelTol * expected_b(nr.force));
  EXPECT_NEAR(nr.contact_radius, std::sqrt(kR * overlap), 1e-15);  // stiffness geometry kept
  EXPECT_NEAR(Eq6Rolling::magnitude(2.0, nr), 0.375 * 2.0 * expected_b(nr.force) * nr.force,
              kRelTol * nr.force * expected_b(nr.force));
}

TEST(ContactEq6Radius, HertzNormalGivesTheSameTorqueAtAnyStiffnessModulus) {
  // The same normal force F at stiffness moduli 1e7, 1e8, 1e9 Pa (Hertz overlap
  // δ = (3F / (4 E* sqrt(R*)))^(2/3)): b and the eq. (6) torque are the same.
  const double F = 0.3;
  for (double E : {1e7, 1e8, 1e9}) {
    PairParams p = reduced_pair();
    p.E_eff = E;
    const double overlap = std::pow(3.0 * F / (4.0 * E * std::sqrt(kR)), 2.0 / 3.0);
    const NormalResult nr = HertzNormal::eval(p, overlap, 0.0, kM, kR);
    EXPECT_NEAR(nr.force, F, 1e-12) << E;
    EXPECT_NEAR(nr.rolling_contact_radius, expected_b(F), kRelTol * expected_b(F)) << E;
    EXPECT_NEAR(Eq6Rolling::magnitude(1.0, nr), 0.375 * expected_b(F) * F, 1e-15) << E;
  }
}

TEST(ContactEq6Radius, UnreducedModulusKeepsTheGeometricRadius) {
  PairParams p = reduced_pair();
  p.rolling_E_eff_Pa = 0.0;
  const double overlap = 2e-5;
  EXPECT_DOUBLE_EQ(LinearNormal::eval(p, overlap, 0.0, kM, kR).rolling_contact_radius,
                   std::sqrt(kR * overlap));
  EXPECT_DOUBLE_EQ(HertzNormal::eval(p, overlap, 0.0, kM, kR).rolling_contact_radius,
                   std::sqrt(kR * overlap));
}

TEST(ContactEq6Radius, PairTableTakesEStarFromThePhysicalModuli) {
  support::TestSetup set;  // sinter (ν 0.25) and a steel wall (210 GPa, ν 0.3)
  set.youngs_modulus_Pa = 1e7;
  set.youngs_modulus_reduced = true;
  EXPECT_THROW(support::make_materials(set), InputError);  // reduced without a physical modulus
  set.physical_youngs_modulus_Pa = 3.5e9;
  const MaterialTable m = support::make_materials(set);
  ContactSettings c;
  c.normal = "hertz";
  ParticleScale scale;
  scale.min_radius_m = scale.max_radius_m = 0.005;
  scale.min_density_kg_per_m3 = scale.max_density_kg_per_m3 = 3300;
  const PairTable t(m, c, scale);
  // 1/E* = (1 − ν_i²)/E_i + (1 − ν_j²)/E_j with the physical moduli.
  const double pp = 3.5e9 / (2 * (1 - 0.0625));
  const double pw = 1.0 / ((1 - 0.0625) / 3.5e9 + (1 - 0.09) / 210e9);
  EXPECT_NEAR(t(0, 0).rolling_E_eff_Pa, pp, 1e-6 * pp);
  EXPECT_NEAR(t(0, 1).rolling_E_eff_Pa, pw, 1e-6 * pw);
  EXPECT_NEAR(t(0, 0).E_eff, 1e7 / (2 * (1 - 0.0625)), 1e-3);  // the stiffness stays reduced
}

// --- attractive normal force: item 3 of issue 8 --------------------------------------------

TEST(ContactAttractiveNormal, SliderAndRollingTorqueSeeNoAttraction) {
  const PairParams p = reduced_pair();
  // Separating fast at a small overlap: the dashpot outweighs the spring, F_n < 0 (eq. (4)).
  const double overlap = 1e-7, v_n = 0.5;
  const Vec3 n = Vec3::UnitZ(), v_t(0.1, 0.0, 0.0);
  for (const NormalResult& nr :
       {LinearNormal::eval(p, overlap, v_n, kM, kR), HertzNormal::eval(p, overlap, v_n, kM, kR)}) {
    ASSERT_LT(nr.force, 0.0);
    Vec3 xi(1e-5, 0.0, 0.0);
    EXPECT_EQ(LinearHistoryTangential::eval(p, nr, n, v_t, xi, kM, 1e-5).norm(), 0.0);
    xi = Vec3(1e-5, 0.0, 0.0);
    EXPECT_EQ(MindlinTangential::eval(p, nr, n, v_t, xi, kM, 1e-5).norm(), 0.0);
    EXPECT_EQ(Eq6Rolling::magnitude(4.0, nr), 0.0);
  }
}

TEST(ContactAttractiveNormal, CompressiveForceStillCapsAtMuFn) {
  const PairParams p = reduced_pair();
  NormalResult nr = LinearNormal::eval(p, 1e-4, 0.0, kM, kR);
  Vec3 xi(1.0, 0.0, 0.0);  // far beyond the slider: the cap holds
  const Vec3 F = LinearHistoryTangential::eval(p, nr, Vec3::UnitZ(), Vec3::Zero(), xi, kM, 1e-5);
  EXPECT_NEAR(F.norm(), p.friction * nr.force, 1e-12);
}

}  // namespace

// The cube root of eq. (6)'s contact radius equals the C library's to a few ulp over the whole
// range of doubles, including 0, the far ends and the special values.
// Largest relative difference from the C library's cbrt over a ∈ [10^lo, 10^hi], log-uniform.
template <class F>
double worst_against_cbrt(F cube_root_of, double lo, double hi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> exponent(lo, hi);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double a = std::pow(10.0, exponent(rng));
    worst = std::max(worst, std::abs(cube_root_of(a) - std::cbrt(a)) / std::cbrt(a));
  }
  return worst;
}

// The branch-free form the vectorised contact loop uses: the same few ulp over the range it
// promises (a contact's argument is above 1e-30), 0 at 0.
TEST(ContactCubeRoot, BranchFreeFormEqualsTheLibraryOverItsRange) {
  EXPECT_LT(worst_against_cbrt(cube_root_nonnegative, -280.0, 290.0, 12),
            4.0 * std::numeric_limits<double>::epsilon());
  EXPECT_EQ(cube_root_nonnegative(0.0), 0.0);
  EXPECT_EQ(cube_root_nonnegative(-0.0), 0.0);
}

TEST(ContactCubeRoot, EqualsTheLibraryCubeRootToAFewUlp) {
  EXPECT_LT(worst_against_cbrt(cube_root, -307.0, 307.0, 11),
            4.0 * std::numeric_limits<double>::epsilon());
  EXPECT_EQ(cube_root(0.0), 0.0);
  EXPECT_EQ(cube_root(27.0), 3.0);
  EXPECT_EQ(cube_root(std::numeric_limits<double>::infinity()),
            std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(cube_root(std::nan(""))));
  EXPECT_EQ(cube_root(std::numeric_limits<double>::denorm_min()),
            std::cbrt(std::numeric_limits<double>::denorm_min()));
}
