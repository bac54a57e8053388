#include "state_hash.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>
#include <vector>

#include <fmt/format.h>
#include <xxhash.h>

namespace silodem {

namespace {

/// Streams plain values into an XXH3 state.
class Hasher {
 public:
  Hasher() : st_(XXH3_createState()) { XXH3_64bits_reset(st_); }
  ~Hasher() { XXH3_freeState(st_); }
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;
  template <class T>
  void add(const T& v) {
    XXH3_64bits_update(st_, &v, sizeof(T));
  }
  std::uint64_t digest() const { return XXH3_64bits_digest(st_); }

 private:
  XXH3_state_t* st_;
};

}  // namespace

std::uint64_t state_hash(const ParticleStore& s, const NeighborList& list, Step step) {
  std::vector<Index> by_id(s.size());
  std::iota(by_id.begin(), by_id.end(), Index{0});
  std::sort(by_id.begin(), by_id.end(), [&](Index a, Index b) { return s.id[a] < s.id[b]; });
  Hasher h;
  for (Index i : by_id) {
    h.add(s.id[i]);
    h.add(i);
    for (const auto* a : {&s.x, &s.y, &s.vx, &s.vy, &s.omega, &s.wall_sx, &s.wall_sy, &s.floor_sx,
                          &s.floor_sy})
      h.add((*a)[i]);
    h.add(s.exited[i]);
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
    h.add(a);
    h.add(b);
    h.add(hx);
    h.add(hy);
  }
  h.add(step);
  return h.digest();
}

std::string hash_hex(std::uint64_t h) { return fmt::format("{:016x}", h); }

}  // namespace silodem
