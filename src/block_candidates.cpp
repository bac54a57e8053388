#include "block_candidates.hpp"

#include <algorithm>
#include <array>

#include "avx512_lanes.hpp"

namespace silodem {

namespace {

/// Half stencil: every unordered pair of neighbouring cells is visited from exactly one side.
constexpr std::array<std::array<int, 2>, 4> kStencil{{{1, 0}, {1, 1}, {1, -1}, {0, 1}}};

/// Slots past a buffer's (and a row's output's) last one: whole vectors are loaded and stored.
constexpr std::size_t kSlack = 8;

/// Copies the particles of sorted positions [q0, q1) to the buffer from slot n on.
void append_cell(const CellSort& cells, const ParticleStore& s, Index q0, Index q1,
                 StencilBuffer& buf, std::size_t& n) {
  for (Index q = q0; q < q1; ++q, ++n) {
    const Index j = cells.order[q];
    buf.index[n] = j;
    buf.x[n] = s.x[j];
    buf.y[n] = s.y[j];
    buf.radius[n] = s.radius[j];
    buf.frozen[n] = s.frozen[j] != 0 ? 1 : 0;  // 0 or 1: the scalar test ands the flags
  }
}

}  // namespace

void find_block_candidates(const CellGrid& g, const CellSort& cells, const ParticleStore& s,
                           double skin, int b, DefaultInitVector<Index>& partners,
                           std::span<Index> count, StencilBuffer& buf) {
  const int bx = b / g.nby, by = b % g.nby;
  const int cx0 = bx * g.block_w, cx1 = std::min(g.ncx, cx0 + g.block_w);
  const int cy0 = by * g.block_h, cy1 = std::min(g.ncy, cy0 + g.block_h);
  const auto& begin = cells.cell_begin;
  for (int cy = cy0; cy < cy1; ++cy) {
    for (int cx = cx0; cx < cx1; ++cx) {
      const int k = g.cell_key(cx, cy);
      const Index p0 = begin[k], p1 = begin[k + 1];
      if (p0 == p1) continue;
      // The buffer: this cell, then its stencil cells in the stencil's order.
      std::array<std::array<Index, 2>, 1 + kStencil.size()> ranges{};
      ranges[0] = {p0, p1};
      std::size_t nranges = 1, size = static_cast<std::size_t>(p1 - p0);
      for (const auto& off : kStencil) {
        const int nx = cx + off[0], ny = cy + off[1];
        if (nx < 0 || nx >= g.ncx || ny < 0 || ny >= g.ncy) continue;
        const int kn = g.cell_key(nx, ny);
        ranges[nranges++] = {begin[kn], begin[kn + 1]};
        size += static_cast<std::size_t>(begin[kn + 1] - begin[kn]);
      }
      buf.make_room(size + kSlack);
      std::size_t n = 0;
      for (std::size_t r = 0; r < nranges; ++r)
        append_cell(cells, s, ranges[r][0], ranges[r][1], buf, n);
      // Each row against the buffer's later slots: every slot is written and kept by
      // advancing (no branch per test), in room made for the row (not for the whole cell: a
      // cell that clamping filled with thousands of particles would need their square).
      const auto rows = static_cast<std::size_t>(p1 - p0);
      const Index* __restrict bi = buf.index.data();
      const double* __restrict bxs = buf.x.data();
      const double* __restrict bys = buf.y.data();
      const double* __restrict br = buf.radius.data();
      const std::uint8_t* __restrict bf = buf.frozen.data();
      for (std::size_t m = 0; m < rows; ++m) {
        const std::size_t row_start = partners.size();
        partners.resize(row_start + (size - m - 1) + kSlack);
        Index* __restrict out = partners.data() + row_start;
        const double xi = bxs[m], yi = bys[m], ri = br[m];
        const unsigned fi = bf[m];
        std::size_t w = 0;
        std::size_t c = m + 1;
#if SILODEM_AVX512
        // 8 slots at a time, the same tests and order; lanes past the buffer's end are
        // masked off (their slack is read, never kept).
        const __m512d vx = _mm512_set1_pd(xi), vy = _mm512_set1_pd(yi);
        const __m512d vr = _mm512_set1_pd(ri), vskin = _mm512_set1_pd(skin);
        for (; c < size; c += 8) {
          const __m512d dx = _mm512_sub_pd(vx, _mm512_loadu_pd(bxs + c));
          const __m512d dy = _mm512_sub_pd(vy, _mm512_loadu_pd(bys + c));
          const __m512d cut = _mm512_add_pd(_mm512_add_pd(vr, _mm512_loadu_pd(br + c)), vskin);
          const __m512d rsq = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
          __mmask8 keep = _mm512_cmp_pd_mask(rsq, _mm512_mul_pd(cut, cut), _CMP_LE_OQ);
          const std::size_t left = size - c;
          if (left < 8) keep &= static_cast<__mmask8>((1u << left) - 1u);
          if (fi != 0) {
            const __m128i f8 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(bf + c));
            keep &= static_cast<__mmask8>(~_mm_test_epi8_mask(f8, f8));
          }
          const __m256i j8 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bi + c));
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + w),
                              _mm256_maskz_compress_epi32(keep, j8));
          w += static_cast<std::size_t>(__builtin_popcount(keep));
        }
#endif
        // The whole row where AVX-512 is not there (the vector loop leaves nothing).
        for (; c < size; ++c) {
          const double dx = xi - bxs[c], dy = yi - bys[c];
          const double cut = ri + br[c] + skin;
          const bool keep = (dx * dx + dy * dy <= cut * cut) & ((fi & bf[c]) == 0);
          out[w] = bi[c];
          w += keep ? 1 : 0;
        }
        count[p0 + static_cast<Index>(m)] = static_cast<Index>(w);
        partners.resize(row_start + w);
      }
    }
  }
}

}  // namespace silodem
