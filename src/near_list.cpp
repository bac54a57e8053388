// The near list: the entries of the Verlet list that can touch before the grains move again
// by half the near skin (NeighborList::filter_team).
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>
#if defined(__AVX2__) && defined(__BMI2__)
#include <immintrin.h>
#endif

#include "avx2_lanes.hpp"
#include "neighbor_list.hpp"
#include "team_loop.hpp"

namespace silodem {

namespace {

/// Candidate arrays read and near-list arrays written by the filter (raw pointers: g++ would
/// otherwise reload each vector's address after every store).
struct FilterStreams {
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict rad;
  const Index* __restrict ci;
  const Index* __restrict cj;
  const double* __restrict cm;
  const double* __restrict crj;
  const double* __restrict chx;
  const double* __restrict chy;
  Index* __restrict pi;
  Index* __restrict pj;
  Index* __restrict src;
  double* __restrict pm;
  double* __restrict prj;
  double* __restrict phx;
  double* __restrict phy;
  std::uint8_t* __restrict marks;
};

/// Whether candidate k is kept: within reach of touching, or with a history.
inline bool near_entry(const FilterStreams& f, Index k, double reach) {
  const Index i = f.ci[k], j = f.cj[k];
  const double dx = f.x[i] - f.x[j], dy = f.y[i] - f.y[j];
  const double cut = f.rad[i] + f.crj[k] + reach;
  return closer_than(dx, dy, cut) || f.chx[k] != 0.0 || f.chy[k] != 0.0;
}

/// Marks the candidates of [k0, k1) that are kept (1) or not (0); returns how many are kept.
Index mark_scalar(const FilterStreams& f, Index k0, Index k1, double reach) {
  Index kept = 0;
  for (Index k = k0; k < k1; ++k) {
    const bool keep = near_entry(f, k, reach);
    f.marks[k] = keep ? 1 : 0;
    kept += keep ? 1 : 0;
  }
  return kept;
}

/// Copies the marked candidates of [k0, k1) to the near list's entries [q, q_end) (as many
/// as are marked). Branch-free: every candidate is written, and kept by advancing; the loop
/// ends once all are there, so that nothing lands past q_end.
void compact_scalar(const FilterStreams& f, Index k0, Index k1, Index q, Index q_end) {
  for (Index k = k0; k < k1 && q < q_end; ++k) {
    f.pi[q] = f.ci[k];
    f.pj[q] = f.cj[k];
    f.pm[q] = f.cm[k];
    f.prj[q] = f.crj[k];
    f.phx[q] = f.chx[k];
    f.phy[q] = f.chy[k];
    f.src[q] = k;
    q += f.marks[k];
  }
}

/// Both in one pass, from entry q on; returns the entry after the last one kept. The write
/// past it lands in the list's slack or in the next thread's part, which that thread
/// writes later (filter_team).
Index place_scalar(const FilterStreams& f, Index k0, Index k1, Index q, double reach) {
  for (Index k = k0; k < k1; ++k) {
    f.marks[k] = near_entry(f, k, reach) ? 1 : 0;
    compact_scalar(f, k, k + 1, q, q + 1);
    q += f.marks[k];
  }
  return q;
}

#if SILODEM_AVX512
/// Which of the 16 candidates from k are kept (the pair pass's selection).
inline __mmask16 keep16(const FilterStreams& f, Index k, double reach) {
  using avx512::gather8, avx512::half;
  const __m512d zero = _mm512_setzero_pd();
  const __m512d vreach = _mm512_set1_pd(reach);
  const __m512i vi16 = _mm512_loadu_si512(f.ci + k);
  const __m512i vj16 = _mm512_loadu_si512(f.cj + k);
  __mmask16 keep = 0;
  for (int h = 0; h < 2; ++h) {
    const __m256i vi = half(vi16, h), vj = half(vj16, h);
    const Index kh = k + 8 * h;
    const __m512d dx = _mm512_sub_pd(gather8(vi, f.x), gather8(vj, f.x));
    const __m512d dy = _mm512_sub_pd(gather8(vi, f.y), gather8(vj, f.y));
    const __m512d cut =
        _mm512_add_pd(_mm512_add_pd(gather8(vi, f.rad), _mm512_loadu_pd(f.crj + kh)), vreach);
    const __m512d rsq = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    const __mmask8 m = _mm512_cmp_pd_mask(rsq, _mm512_mul_pd(cut, cut), _CMP_LT_OQ) |
                       _mm512_cmp_pd_mask(_mm512_loadu_pd(f.chx + kh), zero, _CMP_NEQ_UQ) |
                       _mm512_cmp_pd_mask(_mm512_loadu_pd(f.chy + kh), zero, _CMP_NEQ_UQ);
    keep |= static_cast<__mmask16>(m) << (8 * h);
  }
  return keep;
}

/// Stores the kept ones of the 16 candidates from k at entry q on (compacting by mask);
/// returns the entry after them.
inline Index store16(const FilterStreams& f, Index k, Index q, __mmask16 keep) {
  _mm512_storeu_si512(f.pi + q, _mm512_maskz_compress_epi32(keep, _mm512_loadu_si512(f.ci + k)));
  _mm512_storeu_si512(f.pj + q, _mm512_maskz_compress_epi32(keep, _mm512_loadu_si512(f.cj + k)));
  _mm512_storeu_si512(f.src + q, _mm512_maskz_compress_epi32(
                                     keep, _mm512_add_epi32(_mm512_set1_epi32(k), avx512::lane16())));
  for (int h = 0; h < 2; ++h) {
    const auto m = static_cast<__mmask8>(keep >> (8 * h));
    const Index kh = k + 8 * h;
    _mm512_storeu_pd(f.pm + q, _mm512_maskz_compress_pd(m, _mm512_loadu_pd(f.cm + kh)));
    _mm512_storeu_pd(f.prj + q, _mm512_maskz_compress_pd(m, _mm512_loadu_pd(f.crj + kh)));
    _mm512_storeu_pd(f.phx + q, _mm512_maskz_compress_pd(m, _mm512_loadu_pd(f.chx + kh)));
    _mm512_storeu_pd(f.phy + q, _mm512_maskz_compress_pd(m, _mm512_loadu_pd(f.chy + kh)));
    q += __builtin_popcount(m);
  }
  return q;
}

inline void store_marks16(const FilterStreams& f, Index k, __mmask16 keep) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(f.marks + k), _mm_maskz_set1_epi8(keep, 1));
}
#endif

#if SILODEM_AVX2
/// Which of the 4 candidates from k are kept (as keep16, with scalar loads for the gathers).
inline unsigned keep4(const FilterStreams& f, Index k, double reach) {
  using avx2::load4;
  const __m256d zero = _mm256_setzero_pd();
  const Index* ci = f.ci + k;
  const Index* cj = f.cj + k;
  const __m256d dx = _mm256_sub_pd(load4(f.x, ci), load4(f.x, cj));
  const __m256d dy = _mm256_sub_pd(load4(f.y, ci), load4(f.y, cj));
  const __m256d cut = _mm256_add_pd(_mm256_add_pd(load4(f.rad, ci), _mm256_loadu_pd(f.crj + k)),
                                    _mm256_set1_pd(reach));
  const __m256d rsq = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
  const __m256d keep =
      _mm256_or_pd(_mm256_cmp_pd(rsq, _mm256_mul_pd(cut, cut), _CMP_LT_OQ),
                   _mm256_or_pd(_mm256_cmp_pd(_mm256_loadu_pd(f.chx + k), zero, _CMP_NEQ_UQ),
                                _mm256_cmp_pd(_mm256_loadu_pd(f.chy + k), zero, _CMP_NEQ_UQ)));
  return static_cast<unsigned>(_mm256_movemask_pd(keep));
}

/// Stores the kept ones of the 4 candidates from k at entry q on; returns the entry after them.
inline Index store4(const FilterStreams& f, Index k, Index q, unsigned keep) {
  using avx2::compress4;
  const auto ints = [&](Index* out, __m128i v) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + q), compress4(v, keep));
  };
  const auto doubles = [&](double* out, const double* in) {
    _mm256_storeu_pd(out + q, compress4(_mm256_loadu_pd(in + k), keep));
  };
  ints(f.pi, _mm_loadu_si128(reinterpret_cast<const __m128i*>(f.ci + k)));
  ints(f.pj, _mm_loadu_si128(reinterpret_cast<const __m128i*>(f.cj + k)));
  ints(f.src, _mm_add_epi32(_mm_set1_epi32(k), avx2::lane4()));
  doubles(f.pm, f.cm);
  doubles(f.prj, f.crj);
  doubles(f.phx, f.chx);
  doubles(f.phy, f.chy);
  return q + __builtin_popcount(keep);
}

/// The 4 marks (one byte each) of a 4-bit mask.
inline void store_marks4(const FilterStreams& f, Index k, unsigned keep) {
  std::uint32_t m = 0;
  for (int l = 0; l < 4; ++l) m |= ((keep >> l) & 1u) << (8 * l);
  std::memcpy(f.marks + k, &m, sizeof m);
}

/// The 4-bit mask of the 4 marks from k (bit l from byte l, each 0 or 1).
inline unsigned load_marks4(const FilterStreams& f, Index k) {
  std::uint32_t m;
  std::memcpy(&m, f.marks + k, sizeof m);
  return (m & 1u) | ((m >> 7) & 2u) | ((m >> 14) & 4u) | ((m >> 21) & 8u);
}
#endif

/// mark_scalar, compact_scalar and place_scalar, 16 candidates at a time where AVX-512 is
/// there, 4 where AVX2 is.
Index mark(const FilterStreams& f, Index k0, Index k1, double reach) {
  Index k = k0, kept = 0;
#if SILODEM_AVX512
  for (; k + 16 <= k1; k += 16) {
    const __mmask16 keep = keep16(f, k, reach);
    store_marks16(f, k, keep);
    kept += __builtin_popcount(keep);
  }
#elif SILODEM_AVX2
  for (; k + 4 <= k1; k += 4) {
    const unsigned keep = keep4(f, k, reach);
    store_marks4(f, k, keep);
    kept += __builtin_popcount(keep);
  }
#endif
  return kept + mark_scalar(f, k, k1, reach);
}

void compact(const FilterStreams& f, Index k0, Index k1, Index q, Index q_end) {
  Index k = k0;
#if SILODEM_AVX512
  // Whole vectors while they end inside [q, q_end): the next thread's entries follow.
  for (; k + 16 <= k1 && q + 16 <= q_end; k += 16) {
    const __m128i m = _mm_loadu_si128(reinterpret_cast<const __m128i*>(f.marks + k));
    q = store16(f, k, q, _mm_test_epi8_mask(m, m));
  }
#elif SILODEM_AVX2
  for (; k + 4 <= k1 && q + 4 <= q_end; k += 4) q = store4(f, k, q, load_marks4(f, k));
#endif
  compact_scalar(f, k, k1, q, q_end);
}

Index place(const FilterStreams& f, Index k0, Index k1, Index q, double reach) {
  Index k = k0;
#if SILODEM_AVX512
  for (; k + 16 <= k1; k += 16) {
    const __mmask16 keep = keep16(f, k, reach);
    store_marks16(f, k, keep);
    q = store16(f, k, q, keep);
  }
#elif SILODEM_AVX2
  for (; k + 4 <= k1; k += 4) {
    const unsigned keep = keep4(f, k, reach);
    store_marks4(f, k, keep);
    q = store4(f, k, q, keep);
  }
#endif
  return place_scalar(f, k, k1, q, reach);
}

/// Bytes of the marks past the candidates (rows_from_marks reads whole vectors of them).
constexpr std::size_t kMarkSlack = 32;
/// Entries of the near list past the candidates (the compaction stores whole vectors).
constexpr std::size_t kEntrySlack = 16;

/// The near list's rows [r0, r1) into row_begin, from the marks of the candidates it kept,
/// the candidates' rows `crow` and the first row's first entry q; returns the entry after
/// the last row.
Index rows_from_marks(const std::uint8_t* __restrict m, std::span<const Index> crow, Index r0,
                      Index r1, Index q, std::vector<Index>& row_begin) {
  for (Index r = r0; r < r1; ++r) {
    row_begin[r] = q;
    const Index k0 = crow[r], len = crow[r + 1] - k0;
#if defined(__AVX2__) && defined(__BMI2__)
    // The kept marks of the row's (at most 32) candidates in one load, counted as bits: no
    // branch per entry or row (the rows hold about 2 candidates each).
    if (len <= static_cast<Index>(kMarkSlack)) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(m + k0));
      const auto kept = static_cast<std::uint32_t>(
          _mm256_movemask_epi8(_mm256_cmpgt_epi8(v, _mm256_setzero_si256())));
      q += __builtin_popcount(_bzhi_u32(kept, static_cast<unsigned>(len)));
      continue;
    }
#endif
    for (Index k = k0; k < k0 + len; ++k) q += m[k];
  }
  return q;
}

}  // namespace

void NeighborList::begin_filter(const NeighborList& c, FilterFrom from, int parts) {
  if (from == FilterFrom::kBuild) {
    owner = c.owner;
    block_row_begin = c.block_row_begin;
    colour_blocks = c.colour_blocks;
    rows_in_storage_order = c.rows_in_storage_order;
    row_begin.assign(c.num_rows() + 1, 0);
  }
  // Room for all the candidates and a vector more; the arrays keep their capacity from one
  // build to the next, so refilters allocate nothing.
  const std::size_t room = c.num_pairs() + kEntrySlack;
  for (auto* v : {&partner, &pair_owner, &source}) v->resize(room);
  for (auto* v : {&meff, &radius_j, &hist_x, &hist_y}) v->resize(room);
  keep_marks.resize(c.num_pairs() + kMarkSlack);
  // As many window groups as the candidates would need: each thread fills its blocks' own.
  const std::size_t nblocks = block_row_begin.size() - 1;
  Index groups = 0;
  for (std::size_t b = 0; b < nblocks; ++b)
    groups += window_groups(c.row_begin[block_row_begin[b + 1]] - c.row_begin[block_row_begin[b]]);
  group_windows.resize(static_cast<std::size_t>(groups));
  block_window_begin.assign(nblocks + 1, 0);
  block_work.resize(nblocks);
  part_pairs_.assign(static_cast<std::size_t>(parts) + 1, 0);
}

Index NeighborList::kept_before(std::size_t part) const {
  Index pairs = 0;
  for (std::size_t p = 0; p < part; ++p) pairs += part_pairs_[p + 1];
  return pairs;
}

void NeighborList::end_filter() {
  const auto pairs = static_cast<std::size_t>(kept_before(part_pairs_.size() - 1));
  for (auto* v : {&partner, &pair_owner, &source}) v->resize(pairs);
  for (auto* v : {&meff, &radius_j, &hist_x, &hist_y}) v->resize(pairs);
  group_windows.resize(static_cast<std::size_t>(block_window_begin.back()));
}

void NeighborList::filter_team(NeighborList& c, const ParticleStore& s, double reach,
                               FilterFrom from, int first, int last) {
  const int part = omp_get_thread_num(), parts = omp_get_num_threads();
  team_single([&] { begin_filter(c, from, parts); });
  const Index r0 = block_row_begin[first], r1 = block_row_begin[last];
  const Index k0 = c.row_begin[r0], k1 = c.row_begin[r1];
  if (from == FilterFrom::kRefilter) {
    // The history back into this part's candidates (near entries come from the same rows).
    const Index q0 = row_begin[r0], q1 = row_begin[r1];
    std::fill(c.hist_x.begin() + k0, c.hist_x.begin() + k1, 0.0);
    std::fill(c.hist_y.begin() + k0, c.hist_y.begin() + k1, 0.0);
    for (Index q = q0; q < q1; ++q) {
      c.hist_x[source[q]] = hist_x[q];
      c.hist_y[source[q]] = hist_y[q];
    }
    team_barrier();  // every part has read its old entries before the first is overwritten
  }
  const FilterStreams f{s.x.data(),       s.y.data(),        s.radius.data(),   c.pair_owner.data(),
                        c.partner.data(), c.meff.data(),     c.radius_j.data(), c.hist_x.data(),
                        c.hist_y.data(),  pair_owner.data(), partner.data(),    source.data(),
                        meff.data(),      radius_j.data(),   hist_x.data(),     hist_y.data(),
                        keep_marks.data()};
  // The first part's entries start at 0: it marks and places in one pass; the others count
  // first and place once they know where their entries start.
  part_pairs_[part + 1] = part == 0 ? place(f, k0, k1, 0, reach) : mark(f, k0, k1, reach);
  team_barrier();
  const Index q = kept_before(static_cast<std::size_t>(part));
  if (part > 0) compact(f, k0, k1, q, q + part_pairs_[part + 1]);
  rows_from_marks(keep_marks.data(), c.row_begin, r0, r1, q, row_begin);
  if (part == parts - 1) row_begin[c.num_rows()] = kept_before(static_cast<std::size_t>(parts));
  team_barrier();  // every row is known: the blocks' windows and work
  const auto groups_of = [&](int b) {
    return window_groups(row_begin[block_row_begin[b + 1]] - row_begin[block_row_begin[b]]);
  };
  Index g = 0;
  for (int b = 0; b < first; ++b) g += groups_of(b);
  for (int b = first; b < last; ++b) {
    block_window_begin[b] = g;
    refresh_block_windows(b, s.size(), g);
    block_work[b] = block_work_of(b);
    g += groups_of(b);
  }
  const int nblocks = static_cast<int>(block_row_begin.size()) - 1;
  if (part == parts - 1) {
    for (int b = last; b < nblocks; ++b) g += groups_of(b);
    block_window_begin[nblocks] = g;
  }
  team_barrier();
  team_single([&] { end_filter(); });
}

}  // namespace silodem
