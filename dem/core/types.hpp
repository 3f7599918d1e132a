#pragma once
// Basic types shared by every part of the DEM core: vectors, ids, errors.
#include <Eigen/Dense>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace burden::dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using ParticleId = std::uint64_t;  // stable global id; never reused within a run
using Index = std::uint32_t;       // position of a particle in the store (changes on re-sort)

/// True for (+0, +0, +0) exactly. Contact loops clear an ended contact's history only when
/// this is false, so a -0 component (a turned-round zero history) is written over as well and
/// the history holds the same bits as if every ended contact were cleared (exact restart).
inline bool all_bits_zero(const Vec3& v) {
  std::uint64_t b[3];
  std::memcpy(b, v.data(), sizeof b);
  return (b[0] | b[1] | b[2]) == 0;
}

/// An error the user can fix: bad case file, bad geometry, impossible time step.
/// The message names the file, the key, what was expected and what was found.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr double kPi = 3.14159265358979323846;

}  // namespace burden::dem
