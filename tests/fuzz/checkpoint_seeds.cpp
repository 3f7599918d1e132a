// Writes the checkpoint harness's seeds into a folder: real checkpoints of small runs, made by
// this build's own encoder, so that the seeds follow the file format whenever it changes (a
// checked-in file of an older format version would be refused at its fourth field).
//   fuzz_checkpoint_seeds DIR
#include <filesystem>
#include <string>

#include "dem/io/atomic_file.hpp"
#include "dem/io/checkpoint.hpp"

namespace {

using namespace burden::dem;

Checkpoint small_run(int particles, bool coupled) {
  Checkpoint c;
  c.time_s = 0.0125;
  c.step_count = 250;
  if (coupled) c.particles.enable_coupling();
  for (int k = 0; k < particles; ++k) {
    NewParticle p;
    p.position = Vec3(0.02 * k, 0.01, 0.3 - 0.001 * k);
    p.velocity = Vec3(0.0, 0.0, -1.0);
    p.radius_m = 0.005 + 0.001 * (k % 3);
    p.rolling_friction = 0.1;
    p.density_kg_per_m3 = 3300.0;
    c.particles.add(p);
  }
  for (int k = 1; k < particles; ++k)
    c.history.push_back(
        {static_cast<ParticleId>(k - 1), static_cast<ParticleId>(k), Vec3(1e-5, 0.0, -2e-6)});
  c.run_state["pour.inserted"] = std::to_string(particles);
  c.run_state["rng"] = "1 2 3 4 5";
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  write_file_atomic((dir / "empty.bin").string(), encode_checkpoint(Checkpoint{}));
  write_file_atomic((dir / "three.bin").string(), encode_checkpoint(small_run(3, false)));
  write_file_atomic((dir / "coupled.bin").string(), encode_checkpoint(small_run(2, true)));
  return 0;
}
