#include "pair_forces.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cstddef>

#include "avx2_lanes.hpp"
#include "team_loop.hpp"
#include "thread_blocks.hpp"

namespace silodem {

namespace {

using GroupWindows = NeighborList::GroupWindows;

/// Entries handled per batch (about one block column of the reference scene): measured best
/// among 128, 256, 384 and 512 (bench/RESULTS.md), although the scratch arrays exceed L1.
constexpr int kBatch = 512;
/// SIMD width the evaluation is padded to (8 doubles: AVX-512; a multiple of narrower ones).
constexpr int kLanes = 8;
/// The evaluation is padded to 16 lanes: g++ vectorises it 16 at a time (32-bit indices), and
/// a remainder of 8 would run as scalar code.
constexpr int kPad = 16;

/// Contacts of one batch in contiguous arrays, so the force law runs as SIMD. Selection
/// writes everything it has already loaded (indices, centre distance, radii, per-pair
/// values); evaluation gathers only the velocities and spins.
struct ContactBatch {
  // Indices are compacted 16 at a time: 16 entries of slack.
  alignas(64) Index k[kBatch + kPad];
  alignas(64) Index i[kBatch + kPad], j[kBatch + kPad];
  alignas(64) double dx[kBatch + kPad], dy[kBatch + kPad];
  alignas(64) double ri[kBatch + kPad], rj[kBatch + kPad];
  alignas(64) double meff[kBatch + kPad];
  alignas(64) double hx[kBatch + kPad], hy[kBatch + kPad];
  // The row owners' velocities and spins (load_owner_motion).
  alignas(64) double vxi[kBatch + kPad], vyi[kBatch + kPad], wi[kBatch + kPad];
  alignas(64) double fx[kBatch + kPad], fy[kBatch + kPad];
  alignas(64) double tor[kBatch + kPad];  // torque lever: torques are R * tor
};

// The selection stores a group's compacted fields through one address: each array starts
// kStride elements after the one before it.
constexpr std::ptrdiff_t kStride = kBatch + kPad;
static_assert(offsetof(ContactBatch, j) - offsetof(ContactBatch, k) == 2 * kStride * sizeof(Index));
static_assert(offsetof(ContactBatch, hy) - offsetof(ContactBatch, dx) == 6 * kStride * sizeof(double));
static_assert(NeighborList::kWindowGroup == kLanes && NeighborList::kWindow == kLanes,
              "a window group is one half of 16, its windows one vector each");

thread_local ContactBatch t_batch;

/// Pads the batch to whole SIMD lanes with copies of its first contact (evaluated, never
/// scattered).
void pad_batch(ContactBatch& b, int nc) {
  if (nc == 0) return;
  for (int c = nc; c < nc + kPad; ++c) {
    b.k[c] = b.k[0];
    b.i[c] = b.i[0];
    b.j[c] = b.j[0];
    b.dx[c] = b.dx[0];
    b.dy[c] = b.dy[0];
    b.ri[c] = b.ri[0];
    b.rj[c] = b.rj[0];
    b.meff[c] = b.meff[0];
    b.hx[c] = b.hx[0];
    b.hy[c] = b.hy[0];
  }
}

/// Select: finds the entries [k0, k1) that touch (touching exactly is no contact), zeroes
/// the history of those that do not, and compacts the touching ones into the batch. About
/// half the listed pairs touch, so this is branch-free.
template <bool Friction>
int select_contacts(const ParticleStore& s, NeighborList& list, Index k0, Index k1,
                    [[maybe_unused]] const GroupWindows* windows, ContactBatch& b) {
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict rad = s.radius.data();
  const double* __restrict rad_j = list.radius_j.data();
  const Index* __restrict partner = list.partner.data();
  const Index* __restrict owner = list.pair_owner.data();
  const double* __restrict meff = list.meff.data();
  double* __restrict hx = list.hist_x.data();
  double* __restrict hy = list.hist_y.data();
  const int n = k1 - k0;
  int nc = 0;
#if SILODEM_AVX512
  using avx512::gather8, avx512::half;
  const __m512d zero = _mm512_setzero_pd();
  const __m512i lane16 = avx512::lane16();
  // Entries are grouped by row and, after a re-sort, row r is particle r: the owners of 8
  // entries are then often fewer than 8 consecutive particles (the list build found where),
  // and one load and a permute replace a gather.
  const auto owner_values = [&](const double* base, __m256i vi, Index first) {
    if (first < 0) return gather8(vi, base);
    const __m512i rel =
        _mm512_maskz_cvtepi32_epi64(0xff, _mm256_sub_epi32(vi, _mm256_set1_epi32(first)));
    return _mm512_maskz_permutexvar_pd(0xff, rel, _mm512_loadu_pd(base + first));
  };
  // Two groups of 8 per iteration: the indices are compacted 16 at a time.
  for (int q = 0; q < n; q += 2 * kLanes) {
    const Index k = k0 + q;
    const int left = n - q;
    const __mmask16 live = left >= 2 * kLanes ? 0xffff : static_cast<__mmask16>((1u << left) - 1);
    // Dead lanes read particle 0: valid, and masked out below.
    const __m512i vi16 = _mm512_maskz_loadu_epi32(live, owner + k);
    const __m512i vj16 = _mm512_maskz_loadu_epi32(live, partner + k);
    __mmask16 t16 = 0, had = 0;
    // Per half: distances, radii and the histories (a non-zero one marks a pair that touched
    // last time; the touching ones are compacted below).
    __m512d dxs[2], dys[2], ris[2], rjs[2], hxs[2], hys[2];
    for (int h = 0; h < 2; ++h) {
      const __m256i vi = half(vi16, h);
      const __m256i vj = half(vj16, h);
      const __mmask8 live_h = static_cast<__mmask8>(live >> (8 * h));
      const GroupWindows pw = windows[q / kLanes + h];
      __m512d xj, yj;
      if (pw[0] >= 0) {
        // Partners from their two windows: two loads and a permute per field.
        // Lanes from the second window get bit 3, which picks the permute's second source.
        const __m256i da = _mm256_sub_epi32(vj, _mm256_set1_epi32(pw[0]));
        const __mmask8 in_b = _mm256_cmpge_epu32_mask(da, _mm256_set1_epi32(kLanes));
        const __m256i sel =
            _mm256_mask_sub_epi32(da, in_b, vj, _mm256_set1_epi32(pw[1] - kLanes));
        const __m512i idx = _mm512_maskz_cvtepi32_epi64(0xff, sel);
        xj = _mm512_permutex2var_pd(_mm512_loadu_pd(x + pw[0]), idx, _mm512_loadu_pd(x + pw[1]));
        yj = _mm512_permutex2var_pd(_mm512_loadu_pd(y + pw[0]), idx, _mm512_loadu_pd(y + pw[1]));
      } else {
        xj = gather8(vj, x);
        yj = gather8(vj, y);
      }
      dxs[h] = _mm512_sub_pd(owner_values(x, vi, pw[2]), xj);
      dys[h] = _mm512_sub_pd(owner_values(y, vi, pw[2]), yj);
      ris[h] = owner_values(rad, vi, pw[2]);
      rjs[h] = _mm512_maskz_loadu_pd(live_h, rad_j + k + kLanes * h);
      const __m512d radsum = _mm512_add_pd(ris[h], rjs[h]);
      const __m512d rsq =
          _mm512_add_pd(_mm512_mul_pd(dxs[h], dxs[h]), _mm512_mul_pd(dys[h], dys[h]));
      const __mmask8 th = _mm512_cmp_pd_mask(rsq, _mm512_mul_pd(radsum, radsum), _CMP_LT_OQ);
      t16 |= static_cast<__mmask16>(th) << (8 * h);
      hxs[h] = _mm512_maskz_loadu_pd(live_h, hx + k + kLanes * h);
      hys[h] = _mm512_maskz_loadu_pd(live_h, hy + k + kLanes * h);
      const __mmask8 nz = _mm512_cmp_pd_mask(hxs[h], zero, _CMP_NEQ_UQ) |
                          _mm512_cmp_pd_mask(hys[h], zero, _CMP_NEQ_UQ);
      had |= static_cast<__mmask16>(nz) << (8 * h);
    }
    t16 &= live;
    // Only a pair with a history can have one to zero.
    const __mmask16 stopped = had & ~t16 & live;
    _mm512_mask_storeu_pd(hx + k, static_cast<__mmask8>(stopped), zero);
    _mm512_mask_storeu_pd(hy + k, static_cast<__mmask8>(stopped), zero);
    _mm512_mask_storeu_pd(hx + k + kLanes, static_cast<__mmask8>(stopped >> 8), zero);
    _mm512_mask_storeu_pd(hy + k + kLanes, static_cast<__mmask8>(stopped >> 8), zero);
    // One address per group (kStride): g++ would otherwise keep a pointer per array and run
    // out of registers.
    Index* const oi = b.k + nc;
    _mm512_storeu_si512(
        oi, _mm512_maskz_compress_epi32(t16, _mm512_add_epi32(_mm512_set1_epi32(k), lane16)));
    _mm512_storeu_si512(oi + kStride, _mm512_maskz_compress_epi32(t16, vi16));
    _mm512_storeu_si512(oi + 2 * kStride, _mm512_maskz_compress_epi32(t16, vj16));
    for (int h = 0; h < 2; ++h) {
      const __mmask8 t = static_cast<__mmask8>(t16 >> (8 * h));
      const Index kh = k + kLanes * h;
      double* const od = b.dx + nc;
      const auto put = [&](int field, __m512d v) {
        _mm512_storeu_pd(od + field * kStride, _mm512_maskz_compress_pd(t, v));
      };
      put(0, dxs[h]);
      put(1, dys[h]);
      put(2, ris[h]);
      put(3, rjs[h]);
      put(4, _mm512_maskz_loadu_pd(t, meff + kh));
      if constexpr (Friction) {
        put(5, hxs[h]);
        put(6, hys[h]);
      }
      nc += __builtin_popcount(t);
    }
  }
#elif SILODEM_AVX2
  using avx2::compress4, avx2::load4;
  const __m256d zero = _mm256_setzero_pd();
  // Four entries at a time, the owners' and the partners' positions by scalar loads
  // (avx2::load4). Whole groups load plainly; the last, partial one by masked loads (its
  // dead lanes read nothing and index particle 0).
  const auto group = [&]<bool Whole>(Index k, int left) {
    const __m128i live = Whole ? _mm_set1_epi32(-1) : avx2::first_lanes(left);
    const __m256i live_d = avx2::widen(live);
    const auto ints = [&](const Index* a) {
      return Whole ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(a)) : _mm_maskload_epi32(a, live);
    };
    const auto doubles = [&](const double* a) {
      return Whole ? _mm256_loadu_pd(a) : _mm256_maskload_pd(a, live_d);
    };
    const __m128i vi = ints(owner + k);
    const __m128i vj = ints(partner + k);
    // A whole group's indices from memory, a partial one's from the masked vectors.
    const auto ld = [&](const double* base, const Index* idx, __m128i v) {
      return Whole ? load4(base, idx) : load4(base, v);
    };
    const __m256d ri = ld(rad, owner + k, vi);
    const __m256d dx = _mm256_sub_pd(ld(x, owner + k, vi), ld(x, partner + k, vj));
    const __m256d dy = _mm256_sub_pd(ld(y, owner + k, vi), ld(y, partner + k, vj));
    const __m256d rj = doubles(rad_j + k);
    const __m256d radsum = _mm256_add_pd(ri, rj);
    const __m256d rsq = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    __m256d touch = _mm256_cmp_pd(rsq, _mm256_mul_pd(radsum, radsum), _CMP_LT_OQ);
    if constexpr (!Whole) touch = _mm256_and_pd(touch, _mm256_castsi256_pd(live_d));
    const __m256d hxs = doubles(hx + k);
    const __m256d hys = doubles(hy + k);
    // Only a pair with a history (a non-zero one) can have one to zero.
    const __m256d had = _mm256_or_pd(_mm256_cmp_pd(hxs, zero, _CMP_NEQ_UQ),
                                     _mm256_cmp_pd(hys, zero, _CMP_NEQ_UQ));
    const __m256i stopped = _mm256_castpd_si256(_mm256_andnot_pd(touch, had));
    // Contacts end rarely: the masked stores run only for a group where one did.
    if (!_mm256_testz_si256(stopped, stopped)) {
      _mm256_maskstore_pd(hx + k, stopped, zero);
      _mm256_maskstore_pd(hy + k, stopped, zero);
    }
    const auto t = static_cast<unsigned>(_mm256_movemask_pd(touch));
    // One address per group (kStride), as above.
    Index* const oi = b.k + nc;
    _mm_storeu_si128(reinterpret_cast<__m128i*>(oi),
                     compress4(_mm_add_epi32(_mm_set1_epi32(k), avx2::lane4()), t));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(oi + kStride), compress4(vi, t));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(oi + 2 * kStride), compress4(vj, t));
    double* const od = b.dx + nc;
    const auto put = [&](int field, __m256d v) {
      _mm256_storeu_pd(od + field * kStride, compress4(v, t));
    };
    put(0, dx);
    put(1, dy);
    put(2, ri);
    put(3, rj);
    put(4, doubles(meff + k));
    if constexpr (Friction) {
      put(5, hxs);
      put(6, hys);
    }
    nc += __builtin_popcount(t);
  };
  int q = 0;
  for (; q + 4 <= n; q += 4) group.template operator()<true>(k0 + q, 4);
  if (q < n) group.template operator()<false>(k0 + q, n - q);
#else
  for (int q = 0; q < n; ++q) {
    const Index k = k0 + q;
    const Index i = owner[k], j = partner[k];
    const double dx = x[i] - x[j], dy = y[i] - y[j];
    const double radsum = rad[i] + rad_j[k];
    const bool t = closer_than(dx, dy, radsum);
    if (!t) {
      hx[k] = 0.0;
      hy[k] = 0.0;
    }
    // Written unconditionally, kept only if the entry touches (branch-free compaction).
    b.k[nc] = k;
    b.i[nc] = i;
    b.j[nc] = j;
    b.dx[nc] = dx;
    b.dy[nc] = dy;
    b.ri[nc] = rad[i];
    b.rj[nc] = rad_j[k];
    b.meff[nc] = meff[k];
    if constexpr (Friction) {
      b.hx[nc] = hx[k];
      b.hy[nc] = hy[k];
    }
    nc += t ? 1 : 0;
  }
#endif
  pad_batch(b, nc);
  return nc;
}

/// The row owners' velocities (and spins, with friction) of the padded batch into vxi, vyi,
/// wi. Rows in storage order make the owners of 8 consecutive contacts usually fewer than 16
/// consecutive particles: two loads and a permute per array then replace a gather (which g++
/// would build from 8 scalar loads and 7 inserts).
template <bool Friction>
void load_owner_motion(const ParticleStore& s, int padded, ContactBatch& b) {
  const double* __restrict vx = s.vx.data();
  const double* __restrict vy = s.vy.data();
  const double* __restrict w = s.omega.data();
#if SILODEM_AVX512
  const auto n = static_cast<Index>(s.size());
  using avx512::gather8;
  const __m512d zero = _mm512_setzero_pd();
  for (int c = 0; c < padded; c += kLanes) {
    const __m256i vi = _mm256_load_si256(reinterpret_cast<const __m256i*>(b.i + c));
    // Two windows of 8 from the first owner (kept inside the store).
    const Index base = std::min(b.i[c], n - 2 * kLanes);
    const __m256i rel = _mm256_sub_epi32(vi, _mm256_set1_epi32(base));
    const __mmask8 inside = _mm256_cmplt_epu32_mask(rel, _mm256_set1_epi32(2 * kLanes));
    __m512d mx, my, mw = zero;
    if (base >= 0 && inside == 0xff) {
      const __m512i idx = _mm512_maskz_cvtepi32_epi64(0xff, rel);
      const auto pick = [&](const double* a) {
        return _mm512_permutex2var_pd(_mm512_loadu_pd(a + base), idx,
                                      _mm512_loadu_pd(a + base + kLanes));
      };
      mx = pick(vx);
      my = pick(vy);
      if constexpr (Friction) mw = pick(w);
    } else {
      mx = gather8(vi, vx);
      my = gather8(vi, vy);
      if constexpr (Friction) mw = gather8(vi, w);
    }
    _mm512_store_pd(b.vxi + c, mx);
    _mm512_store_pd(b.vyi + c, my);
    if constexpr (Friction) _mm512_store_pd(b.wi + c, mw);
  }
#else
  for (int c = 0; c < padded; ++c) {
    b.vxi[c] = vx[b.i[c]];
    b.vyi[c] = vy[b.i[c]];
    if constexpr (Friction) b.wi[c] = w[b.i[c]];
  }
#endif
}

/// Evaluate: the owners' velocities and spins (load_owner_motion), the partners' by index,
/// and the force law (vectorised).
/// Without friction the spins and histories are not read and no torque is produced.
template <bool UpdateHistory, bool Friction>
void evaluate_contacts(const ParticleStore& s, const HookeParams& p, int nc, ContactBatch& b) {
  const double* __restrict vx = s.vx.data();
  const double* __restrict vy = s.vy.data();
  const double* __restrict w = s.omega.data();
  const int padded = (nc + kPad - 1) / kPad * kPad;
  // Whole lanes only: no scalar remainder loop.
  if (padded % kPad != 0) __builtin_unreachable();
  load_owner_motion<Friction>(s, padded, b);
#pragma omp simd
  for (int c = 0; c < padded; ++c) {
    const Index j = b.j[c];
    const double dx = b.dx[c], dy = b.dy[c];
    const double Ri = b.ri[c], Rj = b.rj[c];
    double hx = Friction ? b.hx[c] : 0.0, hy = Friction ? b.hy[c] : 0.0;
    const double wsum = Friction ? Ri * b.wi[c] + Rj * w[j] : 0.0;
    const ContactResult r = hooke_history_contact<UpdateHistory, Friction>(
        p, dx, dy, dx * dx + dy * dy, Ri + Rj, b.vxi[c] - vx[j], b.vyi[c] - vy[j], wsum,
        b.meff[c], hx, hy);
    b.fx[c] = r.fx;
    b.fy[c] = r.fy;
    if constexpr (Friction) {
      b.hx[c] = hx;
      b.hy[c] = hy;
      b.tor[c] = r.tor;
    }
  }
}

/// Scatter: history back to the list, forces and torques to both grains, in list order.
template <bool Friction>
void scatter_contacts(ParticleStore& s, NeighborList& list, int nc, const ContactBatch& b) {
  double* __restrict fx = s.fx.data();
  double* __restrict fy = s.fy.data();
  double* __restrict tq = s.torque.data();
  double* __restrict hx = list.hist_x.data();
  double* __restrict hy = list.hist_y.data();
  if (nc == 0) return;
  // The row owner's sums in registers along its run of contacts (a row's partners are
  // other particles, so no other write to it comes between): the same additions in the
  // same order, without a store and reload per contact.
  // 64-bit indices: each is sign-extended once, as it is loaded.
  std::ptrdiff_t cur = b.i[0];
  double ax = fx[cur], ay = fy[cur], at = Friction ? tq[cur] : 0.0;
  // The owner's radius, once per run (the product R * tor as the evaluation would form it).
  double ri = b.ri[0];
  for (int c = 0; c < nc; ++c) {
    const std::ptrdiff_t k = b.k[c], i = b.i[c], j = b.j[c];
    if (i != cur) {
      fx[cur] = ax;
      fy[cur] = ay;
      if constexpr (Friction) tq[cur] = at;
      cur = i;
      ax = fx[i];
      ay = fy[i];
      if constexpr (Friction) {
        at = tq[i];
        ri = b.ri[c];
      }
    }
    ax += b.fx[c];
    ay += b.fy[c];
    fx[j] -= b.fx[c];
    fy[j] -= b.fy[c];
    if constexpr (Friction) {
      hx[k] = b.hx[c];
      hy[k] = b.hy[c];
      at -= ri * b.tor[c];
      tq[j] -= b.rj[c] * b.tor[c];
    }
  }
  fx[cur] = ax;
  fy[cur] = ay;
  if constexpr (Friction) tq[cur] = at;
}

template <bool UpdateHistory, bool Friction>
void block_pairs(ParticleStore& s, NeighborList& list, const HookeParams& p, int blk) {
  const Index k0 = list.row_begin[list.block_row_begin[blk]];
  const Index k1 = list.row_begin[list.block_row_begin[blk + 1]];
  ContactBatch* bp = &t_batch;
  // Hides that the batch is thread-local: g++ otherwise re-derives each array's address from
  // the thread pointer inside the selection loop and runs out of registers.
  asm("" : "+r"(bp));
  ContactBatch& b = *bp;
  for (Index k = k0; k < k1; k += kBatch) {
    const auto* windows = list.group_windows.data() + list.block_window_begin[blk] +
                          (k - k0) / NeighborList::kWindowGroup;
    const int nc =
        select_contacts<Friction>(s, list, k, std::min<Index>(k + kBatch, k1), windows, b);
    evaluate_contacts<UpdateHistory, Friction>(s, p, nc, b);
    scatter_contacts<Friction>(s, list, nc, b);
  }
}

template <bool UpdateHistory, bool Friction>
void all_colours(ParticleStore& s, NeighborList& list, const HookeParams& p) {
  const BlockRun run = thread_block_run(list, omp_get_thread_num(), omp_get_num_threads());
  for (const auto& blocks : list.colour_blocks) {
    if (blocks.empty()) continue;
    // This thread's blocks of the colour (the lists are in block order).
    const auto first = std::lower_bound(blocks.begin(), blocks.end(), run.first);
    const auto last = std::lower_bound(first, blocks.end(), run.last);
    for (auto b = first; b != last; ++b) block_pairs<UpdateHistory, Friction>(s, list, p, *b);
    // Colours run one after another.
    team_barrier();
  }
}

}  // namespace

void block_pair_forces(ParticleStore& s, NeighborList& list, const HookeParams& p, int block,
                       bool update_history) {
  with_law_variant(update_history, p, [&](auto update, auto friction) {
    block_pairs<decltype(update)::value, decltype(friction)::value>(s, list, p, block);
  });
}

void accumulate_pair_forces(ParticleStore& s, NeighborList& list, const HookeParams& p,
                            bool update_history) {
  with_law_variant(update_history, p, [&](auto update, auto friction) {
    all_colours<decltype(update)::value, decltype(friction)::value>(s, list, p);
  });
}

}  // namespace silodem
