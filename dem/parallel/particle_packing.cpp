#include "dem/parallel/particle_packing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <numeric>

#include "dem/core/state_stream.hpp"

namespace burden::dem::parallel {

std::string pack_particles(const ParticleStore& p, const std::vector<Index>& which) {
  StateWriter w;
  w.pod(static_cast<std::uint64_t>(which.size()));
  w.pod(static_cast<std::uint8_t>(p.coupled()));
  p.for_each_array([&](const auto& a) {
    std::remove_cv_t<std::remove_reference_t<decltype(a)>> picked;
    if (a.size() == p.size()) {  // not an unused (empty) coupling array
      picked.reserve(which.size());
      for (const Index i : which) picked.push_back(a[i]);
    }
    w.array(picked);
  });
  return w.release();
}

std::size_t unpack_particles(const std::string& bytes, ParticleStore& p,
                             const std::string& source) {
  // Two passes over the buffer: the first only checks it, so that a malformed one leaves the
  // store as it was.
  std::uint64_t n = 0;
  for (const bool append : {false, true}) {
    StateReader r(bytes, source);
    n = r.pod<std::uint64_t>();
    const bool coupled = r.pod<std::uint8_t>() != 0;
    if (coupled != p.coupled())
      throw InputError(fmt::format("{}: the particles come {} coupling arrays, the store here "
                                   "{} them", source, coupled ? "with" : "without",
                                   p.coupled() ? "has" : "has not"));
    const void* coupling[] = {&p.drag_K, &p.drag_u, &p.extra_force, &p.drag_impulse};
    p.for_each_array([&](auto& a) {
      std::remove_reference_t<decltype(a)> received;
      // The coupling arrays of uncoupled stores come and stay empty; the others hold n entries.
      const bool in_use =
          coupled || std::find(std::begin(coupling), std::end(coupling), &a) == std::end(coupling);
      r.array(received, n, !coupled);
      if (in_use && received.size() != n)
        throw InputError(fmt::format("{}: malformed particle buffer (an array of {} entries, "
                                     "{} particles announced)", source, received.size(), n));
      if (append && in_use) a.insert(a.end(), received.begin(), received.end());
    });
    r.finish();
  }
  p.arrays_appended();  // the store's own particles are where they were
  return static_cast<std::size_t>(n);
}

std::string pack_ghost_motion(const ParticleStore& p, const std::vector<Index>& which) {
  std::vector<Vec3> motion;
  motion.reserve(3 * which.size());
  for (const Index i : which) {
    motion.push_back(p.x[i]);
    motion.push_back(p.v[i]);
    motion.push_back(p.omega[i]);
  }
  StateWriter w;
  w.array(motion);
  return w.release();
}

std::size_t ghost_motion_bytes(std::size_t n) {
  return sizeof(std::uint64_t) + 3 * n * sizeof(Vec3);  // StateWriter::array: count, entries
}

std::size_t unpack_ghost_motion(const std::string& bytes, ParticleStore& p, std::size_t first,
                                std::size_t n, const std::string& source) {
  if (first + n > p.size())
    throw InputError(fmt::format("{}: ghosts [{}, {}) beyond the store's {} particles", source,
                                 first, first + n, p.size()));
  StateReader r(bytes, source);
  std::vector<Vec3> motion;
  r.array(motion, 3 * n, false);
  r.finish();
  for (std::size_t k = 0; k < n; ++k) {
    p.x[first + k] = motion[3 * k];
    p.v[first + k] = motion[3 * k + 1];
    p.omega[first + k] = motion[3 * k + 2];
  }
  return n;
}

std::string pack_all_particles(const ParticleStore& p) {
  std::vector<Index> all(p.size());
  std::iota(all.begin(), all.end(), Index(0));
  return pack_particles(p, all);
}

ParticleStore unpack_in_id_order(const std::vector<std::string>& packs, bool coupled,
                                 const std::string& what) {
  ParticleStore out;
  if (coupled) out.enable_coupling();
  for (std::size_t k = 0; k < packs.size(); ++k)
    unpack_particles(packs[k], out, fmt::format("rank {} ({})", k, what));
  std::vector<Index> order(out.size());
  std::iota(order.begin(), order.end(), Index(0));
  std::sort(order.begin(), order.end(), [&](Index a, Index b) { return out.id[a] < out.id[b]; });
  out.permute(order);
  return out;
}

}  // namespace burden::dem::parallel
