// The near list: the entries of the Verlet list that can touch before the grains move again
// by half the near skin (NeighborList::filter_from, return_history).
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>
#if defined(__AVX2__) && defined(__BMI2__)
#include <immintrin.h>
#endif

#include "avx512_lanes.hpp"
#include "neighbor_list.hpp"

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

/// Copies the kept candidates of [k0, k1) to the near list from entry q on; returns the
/// entry after the last one written. Branch-free: every candidate is written, and kept by
/// advancing (the write past the last kept entry lands in the list's slack element).
Index place_scalar(const FilterStreams& f, Index k0, Index k1, Index q, double reach) {
  for (Index k = k0; k < k1; ++k) {
    const bool keep = near_entry(f, k, reach);
    f.pi[q] = f.ci[k];
    f.pj[q] = f.cj[k];
    f.pm[q] = f.cm[k];
    f.prj[q] = f.crj[k];
    f.phx[q] = f.chx[k];
    f.phy[q] = f.chy[k];
    f.src[q] = k;
    f.marks[k] = keep ? 1 : 0;
    q += keep ? 1 : 0;
  }
  return q;
}

#if SILODEM_AVX512
/// The same 16 candidates at a time (the pair pass's selection, compacting by mask).
Index place_avx512(const FilterStreams& f, Index k0, Index k1, Index q, double reach) {
  using avx512::gather8, avx512::half;
  const __m512d zero = _mm512_setzero_pd();
  const __m512i lane16 = avx512::lane16();
  const __m512d vreach = _mm512_set1_pd(reach);
  Index k = k0;
  for (; k + 16 <= k1; k += 16) {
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
    _mm_storeu_si128(reinterpret_cast<__m128i*>(f.marks + k), _mm_maskz_set1_epi8(keep, 1));
    _mm512_storeu_si512(f.pi + q, _mm512_maskz_compress_epi32(keep, vi16));
    _mm512_storeu_si512(f.pj + q, _mm512_maskz_compress_epi32(keep, vj16));
    _mm512_storeu_si512(f.src + q, _mm512_maskz_compress_epi32(
                                       keep, _mm512_add_epi32(_mm512_set1_epi32(k), lane16)));
    for (int h = 0; h < 2; ++h) {
      const auto m = static_cast<__mmask8>(keep >> (8 * h));
      const Index kh = k + 8 * h;
      _mm512_storeu_pd(f.pm + q, _mm512_maskz_compress_pd(m, _mm512_loadu_pd(f.cm + kh)));
      _mm512_storeu_pd(f.prj + q, _mm512_maskz_compress_pd(m, _mm512_loadu_pd(f.crj + kh)));
      _mm512_storeu_pd(f.phx + q, _mm512_maskz_compress_pd(m, _mm512_loadu_pd(f.chx + kh)));
      _mm512_storeu_pd(f.phy + q, _mm512_maskz_compress_pd(m, _mm512_loadu_pd(f.chy + kh)));
      q += __builtin_popcount(m);
    }
  }
  return place_scalar(f, k, k1, q, reach);
}
#endif

/// Bytes of the marks past the candidates (rows_from_marks reads whole vectors of them).
constexpr std::size_t kMarkSlack = 32;

/// The near list's rows from the marks of the candidates it kept and the candidates' rows
/// `crow` (rows + 1 of them) into row_begin.
void rows_from_marks(const std::uint8_t* __restrict m, std::span<const Index> crow,
                     std::size_t rows, std::vector<Index>& row_begin) {
  row_begin.resize(rows + 1);
  Index q = 0;
  for (std::size_t r = 0; r < rows; ++r) {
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
  row_begin[rows] = q;
}

}  // namespace

void NeighborList::filter_from(const NeighborList& c, const ParticleStore& s, double reach,
                               bool parallel) {
  owner = c.owner;
  block_row_begin = c.block_row_begin;
  colour_blocks = c.colour_blocks;
  rows_in_storage_order = c.rows_in_storage_order;
  const std::size_t rows = c.num_rows();
  const auto all = static_cast<Index>(c.num_pairs());
  // Room for all the candidates and 16 more (the compaction stores whole vectors), reserved
  // once per build: refilters then allocate nothing.
  constexpr std::size_t kSlack = 16;
  const std::size_t room = c.num_pairs() + kSlack;
  for (auto* v : {&partner, &pair_owner, &source}) v->resize(room);
  for (auto* v : {&meff, &radius_j, &hist_x, &hist_y}) v->resize(room);
  // Slack: rows_from_marks reads the marks in whole vectors.
  keep_marks.resize(c.num_pairs() + kMarkSlack);
  const FilterStreams f{s.x.data(),       s.y.data(),        s.radius.data(),   c.pair_owner.data(),
                        c.partner.data(), c.meff.data(),     c.radius_j.data(), c.hist_x.data(),
                        c.hist_y.data(),  pair_owner.data(), partner.data(),    source.data(),
                        meff.data(),      radius_j.data(),   hist_x.data(),     hist_y.data(),
                        keep_marks.data()};
  // An infinite reach keeps everything (inf * inf compares as larger than any distance).
  // One pass on one thread: it runs once per near_skin / 2 of motion, not every step.
#if SILODEM_AVX512
  const auto pairs = static_cast<std::size_t>(place_avx512(f, 0, all, 0, reach));
#else
  const auto pairs = static_cast<std::size_t>(place_scalar(f, 0, all, 0, reach));
#endif
  for (auto* v : {&partner, &pair_owner, &source}) v->resize(pairs);
  for (auto* v : {&meff, &radius_j, &hist_x, &hist_y}) v->resize(pairs);
  rows_from_marks(keep_marks.data(), c.row_begin, rows, row_begin);
  refresh_group_windows(s.size(), parallel);
  refresh_block_work();
}

void NeighborList::return_history(NeighborList& c) const {
  std::fill(c.hist_x.begin(), c.hist_x.end(), 0.0);
  std::fill(c.hist_y.begin(), c.hist_y.end(), 0.0);
  for (std::size_t q = 0; q < source.size(); ++q) {
    c.hist_x[source[q]] = hist_x[q];
    c.hist_y[source[q]] = hist_y[q];
  }
}

}  // namespace silodem
