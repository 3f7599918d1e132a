#include "dem/parallel/ghost_contacts.hpp"

#include <vector>

#include "dem/simulation/contact_eval.hpp"

namespace burden::dem {
namespace {

/// A batch's pairs copied into a small store of their own: owned particle c at position c,
/// its ghost at m + c, the pair's history at slot c + 1 (slot 0: zero, as evaluate_contacts
/// expects). evaluate_contacts reads both particles of a pair from one set of arrays; so it
/// runs unchanged, with the arithmetic of a pair of owned particles. The pairs across a face
/// are few; the copies cost little.
struct PairScratch {
  std::vector<double> x, v, omega, radius, mass, alpha, history;
  std::vector<int> material;
  std::vector<Index> row, entry;  // per contact: the owned particle and the GhostPairs entry
  void clear() {
    row.clear();
    entry.clear();
  }
};

void copy_particle(const ParticleStore& p, std::size_t i, PairScratch& s, std::size_t at) {
  for (int d = 0; d < 3; ++d) {
    s.x[3 * at + d] = p.x[i][d];
    s.v[3 * at + d] = p.v[i][d];
    s.omega[3 * at + d] = p.omega[i][d];
  }
  s.radius[at] = p.radius[i];
  s.mass[at] = p.mass[i];
  s.alpha[at] = p.alpha[i];
  s.material[at] = p.material[i];
}

template <class Normal, class Tangential, class Rolling>
void evaluate_and_add(ParticleStore& owned, const ParticleStore& ghosts, GhostPairs& g,
                      const PairTable& pairs, double dt, PairScratch& s, ContactBatch& b) {
  const std::size_t m = s.row.size();
  if (m == 0) return;
  for (auto* a : {&s.x, &s.v, &s.omega}) a->resize(6 * m);
  for (auto* a : {&s.radius, &s.mass, &s.alpha}) a->resize(2 * m);
  s.material.resize(2 * m);
  s.history.assign(3 * (m + 1), 0.0);
  for (std::size_t c = 0; c < m; ++c) {
    copy_particle(owned, s.row[c], s, c);
    copy_particle(ghosts, g.partner()[s.entry[c]], s, m + c);
    const Vec3& h = g.history()[s.entry[c]];
    for (int d = 0; d < 3; ++d) s.history[3 * (c + 1) + d] = h[d];
    b.i[c] = static_cast<Index>(c);
    b.j[c] = static_cast<Index>(m + c);
    b.s[c] = static_cast<Index>(c + 1);
  }
  const ContactInputs in{s.x.data(),     s.v.data(),        s.omega.data(), s.radius.data(),
                         s.mass.data(),  s.alpha.data(),    s.material.data(), &pairs,
                         s.history.data(), dt};
  evaluate_contacts<Normal, Tangential, Rolling>(in, b, m);
  for (std::size_t c = 0; c < m; ++c) {
    const Index i = s.row[c];
    owned.force[i] += Vec3(b.fx[c], b.fy[c], b.fz[c]);
    owned.torque[i] += Vec3(b.tix[c], b.tiy[c], b.tiz[c]);
    if constexpr (Rolling::enabled) owned.rolling_torque[i] += b.rolling_i[c];
    if constexpr (Tangential::has_history) g.history()[s.entry[c]] = Vec3(b.hx[c], b.hy[c], b.hz[c]);
  }
  s.clear();
}

template <class Normal, class Tangential, class Rolling>
void ghost_contacts(ParticleStore& owned, const ParticleStore& ghosts, GhostPairs& g,
                    const PairTable& pairs, double dt) {
  // Kept from step to step: the batch's eighteen arrays were allocated at every step.
  thread_local PairScratch s;
  thread_local ContactBatch b;
  b.reserve(ContactBatch::kSize);
  s.clear();
  const std::vector<Index>& off = g.offsets();
  for (const Index i : g.rows())
    for (Index e = off[i]; e < off[i + 1]; ++e) {
      const Index j = g.partner()[e];
      const double sum_r = owned.radius[i] + ghosts.radius[j];
      if ((owned.x[i] - ghosts.x[j]).squaredNorm() >= sum_r * sum_r) {
        g.history()[e] = Vec3::Zero();  // apart: the history goes, as in the owned list
        continue;
      }
      s.row.push_back(i);
      s.entry.push_back(e);
      if (s.row.size() == ContactBatch::kSize)
        evaluate_and_add<Normal, Tangential, Rolling>(owned, ghosts, g, pairs, dt, s, b);
    }
  evaluate_and_add<Normal, Tangential, Rolling>(owned, ghosts, g, pairs, dt, s, b);
}

template <class Normal, class Tangential, class Rolling>
struct GhostContactsOf {
  static constexpr GhostContactFn fn = &ghost_contacts<Normal, Tangential, Rolling>;
};

}  // namespace

GhostContactFn make_ghost_contacts(const std::string& normal, const std::string& tangential,
                                   const std::string& rolling) {
  return pick_contact_models<GhostContactsOf>(normal, tangential, rolling);
}

}  // namespace burden::dem
