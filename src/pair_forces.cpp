#include "pair_forces.hpp"

#include "team_loop.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cstdint>

namespace silodem {

namespace {

/// Entries handled per batch: the batch's scratch arrays stay in L1.
constexpr int kBatch = 256;
/// SIMD width the evaluation is padded to (8 doubles: AVX-512; a multiple of narrower ones).
constexpr int kLanes = 8;

/// Contacts of one batch: indices and results in contiguous arrays so the force law runs
/// as SIMD.
struct ContactBatch {
  alignas(64) std::uint8_t touch[kBatch];
  alignas(64) Index k[kBatch + kLanes];
  alignas(64) double hx[kBatch + kLanes], hy[kBatch + kLanes];
  alignas(64) double fx[kBatch + kLanes], fy[kBatch + kLanes];
  alignas(64) double ti[kBatch + kLanes], tj[kBatch + kLanes];
};

thread_local ContactBatch t_batch;

/// Select: flags the entries [k0, k1) that touch (touching exactly is no contact) and zeroes
/// the history of the others; then compacts the touching ones. About half the listed pairs
/// touch, so both steps are branch-free.
int select_contacts(const ParticleStore& s, NeighborList& list, Index k0, Index k1,
                    ContactBatch& b) {
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict rad = s.radius.data();
  const Index* __restrict partner = list.partner.data();
  const Index* __restrict owner = list.pair_owner.data();
  double* __restrict hx = list.hist_x.data();
  double* __restrict hy = list.hist_y.data();
  std::uint8_t* __restrict was = list.touch.data() + k0;
  std::uint8_t* __restrict touch = b.touch;
  const int n = k1 - k0;
#pragma omp simd
  for (int q = 0; q < n; ++q) {
    const Index k = k0 + q;
    const Index i = owner[k], j = partner[k];
    const double dx = x[i] - x[j], dy = y[i] - y[j];
    const double radsum = rad[i] + rad[j];
    const bool t = dx * dx + dy * dy < radsum * radsum;
    // Only a pair that touched last time can have a history to zero.
    if (!t && was[q]) {
      hx[k] = 0.0;
      hy[k] = 0.0;
    }
    touch[q] = t ? 1 : 0;
    was[q] = t ? 1 : 0;
  }
  int nc = 0;
  int q = 0;
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__)
  // Compact 16 entries per instruction (vpcompressd); same result as the loop below.
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (; q + 16 <= n; q += 16) {
    const __m128i t = _mm_loadu_si128(reinterpret_cast<const __m128i*>(touch + q));
    const __mmask16 mask = _mm_cmpneq_epi8_mask(t, _mm_setzero_si128());
    const __m512i idx = _mm512_add_epi32(_mm512_set1_epi32(k0 + q), lane);
    _mm512_mask_compressstoreu_epi32(b.k + nc, mask, idx);
    nc += __builtin_popcount(mask);
  }
#endif
  for (; q < n; ++q) {
    b.k[nc] = k0 + q;
    nc += touch[q];
  }
  // Pad to whole SIMD lanes with a copy of the first entry (evaluated, never scattered).
  for (int c = nc; c < nc + kLanes; ++c) b.k[c] = nc > 0 ? b.k[0] : k0;
  return nc;
}

/// Evaluate: gathers each contact's state and applies the force law (vectorised).
template <bool UpdateHistory>
void evaluate_contacts(const ParticleStore& s, const NeighborList& list, const HookeParams& p,
                       int nc, ContactBatch& b) {
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict vx = s.vx.data();
  const double* __restrict vy = s.vy.data();
  const double* __restrict w = s.omega.data();
  const double* __restrict rad = s.radius.data();
  const double* __restrict pair_meff = list.meff.data();
  const Index* __restrict partner = list.partner.data();
  const Index* __restrict owner = list.pair_owner.data();
  const double* __restrict hx0 = list.hist_x.data();
  const double* __restrict hy0 = list.hist_y.data();
  const int padded = (nc + kLanes - 1) / kLanes * kLanes;
  // Whole lanes only: no scalar remainder loop.
  if (padded % kLanes != 0) __builtin_unreachable();
#pragma omp simd
  for (int c = 0; c < padded; ++c) {
    const Index k = b.k[c];
    const Index i = owner[k], j = partner[k];
    const double dx = x[i] - x[j], dy = y[i] - y[j];
    const double rsq = dx * dx + dy * dy;
    const double Ri = rad[i], Rj = rad[j];
    const double meff = pair_meff[k];
    double hx = hx0[k], hy = hy0[k];
    const ContactResult r = hooke_history_contact<UpdateHistory>(
        p, dx, dy, rsq, Ri + Rj, vx[i] - vx[j], vy[i] - vy[j], Ri * w[i] + Rj * w[j], meff, hx, hy);
    b.hx[c] = hx;
    b.hy[c] = hy;
    b.fx[c] = r.fx;
    b.fy[c] = r.fy;
    b.ti[c] = Ri * r.tor;
    b.tj[c] = Rj * r.tor;
  }
}

/// Scatter: history back to the list, forces and torques to both grains, in list order.
void scatter_contacts(ParticleStore& s, NeighborList& list, int nc, const ContactBatch& b) {
  double* __restrict fx = s.fx.data();
  double* __restrict fy = s.fy.data();
  double* __restrict tq = s.torque.data();
  const Index* __restrict partner = list.partner.data();
  const Index* __restrict owner = list.pair_owner.data();
  for (int c = 0; c < nc; ++c) {
    const Index k = b.k[c];
    const Index i = owner[k], j = partner[k];
    list.hist_x[k] = b.hx[c];
    list.hist_y[k] = b.hy[c];
    fx[i] += b.fx[c];
    fy[i] += b.fy[c];
    tq[i] -= b.ti[c];
    fx[j] -= b.fx[c];
    fy[j] -= b.fy[c];
    tq[j] -= b.tj[c];
  }
}

template <bool UpdateHistory>
void block_pairs(ParticleStore& s, NeighborList& list, const HookeParams& p, int blk) {
  const Index k0 = list.row_begin[list.block_row_begin[blk]];
  const Index k1 = list.row_begin[list.block_row_begin[blk + 1]];
  ContactBatch& b = t_batch;
  for (Index k = k0; k < k1; k += kBatch) {
    const int nc = select_contacts(s, list, k, std::min<Index>(k + kBatch, k1), b);
    evaluate_contacts<UpdateHistory>(s, list, p, nc, b);
    scatter_contacts(s, list, nc, b);
  }
}

template <bool UpdateHistory>
void all_colours(ParticleStore& s, NeighborList& list, const HookeParams& p) {
  for (const auto& blocks : list.colour_blocks) {
    // The closing barrier of the loop separates the colours.
    team_for_dynamic(static_cast<long>(blocks.size()),
                     [&](long q) { block_pairs<UpdateHistory>(s, list, p, blocks[q]); });
  }
}

}  // namespace

void accumulate_pair_forces(ParticleStore& s, NeighborList& list, const HookeParams& p,
                            bool update_history) {
  if (update_history)
    all_colours<true>(s, list, p);
  else
    all_colours<false>(s, list, p);
}

}  // namespace silodem
