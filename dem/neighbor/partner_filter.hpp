#pragma once
// The search's inner loop: of a run of candidate partners, the ones a particle owns and
// reaches (NeighborList::search). With AVX-512 eight candidates at a time, the taken ones
// packed by a compress in a register (on Zen 4 a compress straight to memory is microcoded
// and slow); otherwise one at a time, branch-free. Both apply the same ownership rule and
// sum the cut-off in the same order; the vector path's squared distance is formed with fused
// multiply-adds, so a pair within a rounding of the cut-off may be taken by one and not the
// other (the test is exact only up to that last bit either way).
#include <cstddef>
#include <cstdint>

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#endif

#include "dem/core/types.hpp"

namespace burden::dem {

/// The pair {i, j} belongs to the row of i: larger radius owns, equal radii -> smaller id.
inline bool owns(double r_i, ParticleId id_i, double r_j, ParticleId id_j) {
  return (r_i > r_j) | ((r_i == r_j) & (id_i < id_j));  // bitwise: no branch in the search
}

/// Centre distance < reach_owner + reach_partner + extra, written once so that the list and
/// the brute-force reference round identically. A particle's reach is its radius plus half
/// its skin (particle_skin.hpp); `extra` widens the cut-off further (an insertion's drift).
inline bool within_reach(const Vec3& x_owner, const Vec3& x_partner, double reach_owner,
                         double reach_partner, double extra = 0.0) {
  const double cut = reach_owner + reach_partner + extra;
  return (x_partner - x_owner).squaredNorm() < cut * cut;
}

/// Writes to out[m…] the store indices j in [k0, k1) that particle (xi, ri, idi) owns (by
/// the radii R) and reaches (within its reach rho_i plus theirs, Rho), and returns the new
/// count. `X` holds the positions, three doubles per particle. `out` must have room for
/// (k1 − k0) + 8 entries past m (the vector path stores eight at a time and advances over
/// the taken ones only).
inline std::size_t take_partners(const double* X, const double* R, const double* Rho,
                                 const ParticleId* ids, Index k0, Index k1, const Vec3& xi,
                                 double ri, double rho_i, ParticleId idi, Index* out,
                                 std::size_t m) {
  Index k = k0;
#if defined(__AVX512F__) && defined(__AVX512VL__)
  const __m512d x0 = _mm512_set1_pd(xi[0]), y0 = _mm512_set1_pd(xi[1]),
                z0 = _mm512_set1_pd(xi[2]);
  const __m512d r_i = _mm512_set1_pd(ri), reach_i = _mm512_set1_pd(rho_i);
  const __m512i id_i = _mm512_set1_epi64(static_cast<long long>(idi));
  // Eight positions are 24 doubles in three registers a, b, c: x at 0, 3, … 21 of a|b|c.
  const __m512i ab_x = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0);
  const __m512i ab_y = _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0);
  const __m512i ab_z = _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0);
  const __m512i c_x = _mm512_setr_epi64(0, 0, 0, 0, 0, 0, 2, 5);
  const __m512i c_y = _mm512_setr_epi64(0, 0, 0, 0, 0, 0, 3, 6);
  const __m512i c_z = _mm512_setr_epi64(0, 0, 0, 0, 0, 1, 4, 7);
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (; k + 8 <= k1; k += 8) {
    const double* p = X + 3 * std::size_t(k);
    const __m512d a = _mm512_loadu_pd(p), b = _mm512_loadu_pd(p + 8),
                  c = _mm512_loadu_pd(p + 16);
    const __m512d xj = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(a, ab_x, b), 0xC0, c_x, c);
    const __m512d yj = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(a, ab_y, b), 0xE0, c_y, c);
    const __m512d zj = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(a, ab_z, b), 0xE0, c_z, c);
    const __m512d dx = _mm512_sub_pd(xj, x0), dy = _mm512_sub_pd(yj, y0),
                  dz = _mm512_sub_pd(zj, z0);
    const __m512d d2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
    const __m512d r_j = _mm512_loadu_pd(R + k);
    const __m512d cut = _mm512_add_pd(reach_i, _mm512_loadu_pd(Rho + k));  // + 0: exact
    const __mmask8 reached = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(cut, cut), _CMP_LT_OQ);
    const __m512i id_j = _mm512_loadu_si512(ids + k);
    const __mmask8 owned =
        _mm512_cmp_pd_mask(r_i, r_j, _CMP_GT_OQ) |
        (_mm512_cmp_pd_mask(r_i, r_j, _CMP_EQ_OQ) & _mm512_cmplt_epu64_mask(id_i, id_j));
    const __mmask8 take = reached & owned;
    const __m256i index = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lanes);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + m),
                        _mm256_maskz_compress_epi32(take, index));
    m += static_cast<std::size_t>(__builtin_popcount(take));
  }
#endif
  for (; k < k1; ++k) {
    const Vec3 xj(X[3 * std::size_t(k)], X[3 * std::size_t(k) + 1], X[3 * std::size_t(k) + 2]);
    out[m] = k;
    m += owns(ri, idi, R[k], ids[k]) & within_reach(xi, xj, rho_i, Rho[k]);
  }
  return m;
}

}  // namespace burden::dem
