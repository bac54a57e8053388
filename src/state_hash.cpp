#include "state_hash.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>
#include <vector>

#include <fmt/format.h>

#include "xxh3_stream.hpp"

namespace silodem {


std::uint64_t state_hash(const ParticleStore& s, const NeighborList& list, Step step) {
  std::vector<Index> by_id(s.size());
  std::iota(by_id.begin(), by_id.end(), Index{0});
  std::sort(by_id.begin(), by_id.end(), [&](Index a, Index b) { return s.id[a] < s.id[b]; });
  Xxh3Stream h;
  for (Index i : by_id) {
    h.value(s.id[i]);
    h.value(i);
    for (const auto* a : {&s.x, &s.y, &s.vx, &s.vy, &s.omega, &s.wall_sx, &s.wall_sy, &s.floor_sx,
                          &s.floor_sy})
      h.value((*a)[i]);
    h.value(s.exited[i]);
  }
  // Contact history keyed by ids, oriented from the smaller id.
  std::vector<std::tuple<ParticleId, ParticleId, double, double>> pairs;
  for (std::size_t row = 0; row < list.num_rows(); ++row) {
    const Index i = list.owner[row];
    for (Index k = list.row_begin[row]; k < list.row_begin[row + 1]; ++k) {
      if (list.hist_x[k] == 0.0 && list.hist_y[k] == 0.0) continue;
      const Index j = list.partner[k];
      if (s.id[i] < s.id[j])
        pairs.emplace_back(s.id[i], s.id[j], list.hist_x[k], list.hist_y[k]);
      else
        pairs.emplace_back(s.id[j], s.id[i], -list.hist_x[k], -list.hist_y[k]);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [a, b, hx, hy] : pairs) {
    h.value(a);
    h.value(b);
    h.value(hx);
    h.value(hy);
  }
  h.value(step);
  return h.digest();
}

std::string hash_hex(std::uint64_t h) { return fmt::format("{:016x}", h); }

}  // namespace silodem
