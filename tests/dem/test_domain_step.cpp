// The step on the ranks of a Domain (Simulation::set_domain, dem/parallel/domain_decomposition)
// with one rank: the same state, bit for bit, as the step of one process over a flow that
// rebuilds, slides on walls and spins under eq. (6), since with one rank there are no ghosts
// and the rebuild test's reductions return what they are given. The runs on 2 to 4 ranks are
// tests/mpi/test_mpi_step.cpp.
#include <gtest/gtest.h>

#include <memory>

#include "dem/parallel/domain_decomposition.hpp"
#include "test_support.hpp"

namespace burden::dem {
namespace {

TEST(DomainStep, OneRankIsTheStepOfOneProcessBitForBit) {
  const testing::TestSetup setup = testing::box_flow_setup();
  Simulation alone = testing::make_simulation(setup);
  Simulation ranked = testing::make_simulation(setup);
  ranked.set_domain(std::make_shared<parallel::DomainDecomposition>(
      std::make_shared<parallel::SerialCommunicator>(), setup.normal, setup.tangential,
      setup.rolling));
  for (Simulation* sim : {&alone, &ranked}) testing::add_box_flow(*sim, 700, [](int) { return true; });
  alone.run(6000);
  ranked.run(6000);
  const ParticleStore &a = alone.particles(), &b = ranked.particles();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GT(alone.neighbors().builds(), 5u);
  EXPECT_EQ(alone.neighbors().builds(), ranked.neighbors().builds());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]) << i;
    ASSERT_EQ(a.x[i], b.x[i]) << "particle " << a.id[i];
    ASSERT_EQ(a.v[i], b.v[i]) << "particle " << a.id[i];
    ASSERT_EQ(a.omega[i], b.omega[i]) << "particle " << a.id[i];
  }
  EXPECT_EQ(alone.kinetic_energy(), ranked.kinetic_energy());
}

}  // namespace
}  // namespace burden::dem
