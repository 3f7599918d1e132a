#pragma once
// The contact laws over a batch of particle pairs (eqs. (3)-(6)), shared by the force loop
// (dem/simulation/force_loop.cpp: pairs of the owned store) and the pairs across a subdomain
// face (dem/parallel/ghost_contacts.cpp: an owned particle and a ghost).
#include <cmath>
#include <string>
#include <vector>

#include "dem/contact/contact_models.hpp"
#include "dem/contact/contact_settings.hpp"
#include "dem/simulation/force_loop.hpp"
#include "dem/simulation/pair_table.hpp"

namespace burden::dem {

/// The Vec3 array as plain doubles, three per entry (no padding): an index 3 i + d is what a
/// vector gather takes. Null for an empty array (no Vec3 to ask for its data).
inline const double* as_doubles(const std::vector<Vec3>& a) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  return a.empty() ? nullptr : a.front().data();
}

/// What the batch evaluation reads: the store's arrays, the pair table, the pair histories.
struct ContactInputs {
  const double* x;      // positions, 3 per particle (as_doubles)
  const double* v;      // velocities
  const double* omega;  // angular velocities
  const double* radius;
  const double* mass;
  const double* alpha;
  const int* material;
  const PairTable* pairs;
  const double* history;  // tangential displacements, 3 per history slot
  double dt;
};

/// Eqs. (3)-(6) for the m contacts of a batch: normal and tangential force on i, the torques
/// on i and j, eq. (6)'s rolling magnitudes, and the pair's updated history. One iteration per
/// contact without calls or branches the compiler cannot turn into selects (the contact laws
/// are written so), so that the loop runs several contacts per vector instruction; the
/// contacts of a batch are distinct pairs, so no iteration reads what another writes.
template <class Normal, class Tangential, class Rolling>
void evaluate_contacts(const ContactInputs& in, ContactBatch& b, std::size_t m) {
  const Index* bi = b.i.data();
  const Index* bj = b.j.data();
  const Index* bs = b.s.data();
  double* fx = b.fx.data();
  double* fy = b.fy.data();
  double* fz = b.fz.data();
  double* tix = b.tix.data();
  double* tiy = b.tiy.data();
  double* tiz = b.tiz.data();
  double* tjx = b.tjx.data();
  double* tjy = b.tjy.data();
  double* tjz = b.tjz.data();
  double* rolling_i = b.rolling_i.data();
  double* rolling_j = b.rolling_j.data();
  double* hx = b.hx.data();
  double* hy = b.hy.data();
  double* hz = b.hz.data();
  const double* X = in.x;
  const double* V = in.v;
  const double* W = in.omega;
  const double* Hist = in.history;
  const double* Rad = in.radius;
  const double* M = in.mass;
  const double* Alpha = in.alpha;
  const int* Mat = in.material;
  const PairTable& pairs = *in.pairs;
  const double dt = in.dt;
#pragma omp simd
  for (std::size_t c = 0; c < m; ++c) {
    const Index i = bi[c], j = bj[c];
    const std::size_t i3 = 3 * std::size_t(i), j3 = 3 * std::size_t(j);
    // Plain scalars throughout: an array (or anything whose address is taken) would be kept
    // per lane in memory.
    const double dx = X[i3] - X[j3], dy = X[i3 + 1] - X[j3 + 1], dz = X[i3 + 2] - X[j3 + 2];
    const double ri = Rad[i], rj = Rad[j];
    const double sum_r = ri + rj;
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv_dist = 1.0 / dist;
    const double nx = dx * inv_dist, ny = dy * inv_dist, nz = dz * inv_dist;
    const double overlap = sum_r - dist;
    // Contact point splits the overlap in proportion to the radii.
    const double inv_sum_r = 1.0 / sum_r;
    const double ri_c = ri - overlap * ri * inv_sum_r;
    const double rj_c = rj - overlap * rj * inv_sum_r;
    // v_rel = v_i - v_j - (r_i,c ω_i + r_j,c ω_j) × n
    const double sx = ri_c * W[i3] + rj_c * W[j3];
    const double sy = ri_c * W[i3 + 1] + rj_c * W[j3 + 1];
    const double sz = ri_c * W[i3 + 2] + rj_c * W[j3 + 2];
    const double vx = V[i3] - V[j3] - (sy * nz - sz * ny);
    const double vy = V[i3 + 1] - V[j3 + 1] - (sz * nx - sx * nz);
    const double vz = V[i3 + 2] - V[j3 + 2] - (sx * ny - sy * nx);
    const double v_n = vx * nx + vy * ny + vz * nz;
    const double m_eff = M[i] * M[j] / (M[i] + M[j]);
    const double R_eff = ri * rj * inv_sum_r;
    const contact::PairParams& pp = pairs(Mat[i], Mat[j]);
    const contact::NormalResult nr = Normal::eval(pp, overlap, v_n, m_eff, R_eff);
    double ftx = 0.0, fty = 0.0, ftz = 0.0;
    if constexpr (Tangential::has_history) {
      const std::size_t e3 = 3 * std::size_t(bs[c]);  // slot 0: a contact just begun
      const contact::TangentialResult t = contact::tangential_force(
          Tangential::law(pp, nr, m_eff), {nx, ny, nz},
          {vx - v_n * nx, vy - v_n * ny, vz - v_n * nz}, {Hist[e3], Hist[e3 + 1], Hist[e3 + 2]},
          dt);
      // Stored by the accumulation loop: a scatter here would keep the loop scalar.
      hx[c] = t.history.x;
      hy[c] = t.history.y;
      hz[c] = t.history.z;
      ftx = t.force.x;
      fty = t.force.y;
      ftz = t.force.z;
    }
    fx[c] = nr.force * nx + ftx;
    fy[c] = nr.force * ny + fty;
    fz[c] = nr.force * nz + ftz;
    // Torques −r_c n × F_t on both (the normal force has no arm).
    const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;
    tix[c] = -ri_c * cx;
    tiy[c] = -ri_c * cy;
    tiz[c] = -ri_c * cz;
    tjx[c] = -rj_c * cx;
    tjy[c] = -rj_c * cy;
    tjz[c] = -rj_c * cz;
    if constexpr (Rolling::enabled) {
      rolling_i[c] = Rolling::magnitude(Alpha[i], nr);
      rolling_j[c] = Rolling::magnitude(Alpha[j], nr);
    }
  }
}

/// The instantiation of a function template over the contact models for the models' names
/// (validated first: InputError with the valid names): Entry<Normal, Tangential, Rolling>::fn.
template <template <class, class, class> class Entry>
auto pick_contact_models(const std::string& normal, const std::string& tangential,
                         const std::string& rolling) {
  ContactSettings c;
  c.normal = normal;
  c.tangential = tangential;
  c.rolling = rolling;
  c.validate("contact model");
  const auto with_rolling = [&](auto normal_law, auto tangential_law) {
    using N = decltype(normal_law);
    using T = decltype(tangential_law);
    return rolling == "eq6" ? Entry<N, T, contact::Eq6Rolling>::fn
                            : Entry<N, T, contact::NoRolling>::fn;
  };
  const auto with_tangential = [&](auto normal_law) {
    if (tangential == "linear_history")
      return with_rolling(normal_law, contact::LinearHistoryTangential{});
    if (tangential == "mindlin") return with_rolling(normal_law, contact::MindlinTangential{});
    return with_rolling(normal_law, contact::NoTangential{});
  };
  return normal == "hertz" ? with_tangential(contact::HertzNormal{})
                           : with_tangential(contact::LinearNormal{});
}

}  // namespace burden::dem
