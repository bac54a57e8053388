#include "arch_finder.hpp"

#include <algorithm>
#include <map>
#include <queue>

namespace silodem {

namespace {

bool touching(const ParticleStore& s, Index i, Index j) {
  const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], c = s.radius[i] + s.radius[j];
  return dx * dx + dy * dy < c * c;
}

}  // namespace

std::vector<ParticleId> find_arch(const Simulation& sim, int orifice) {
  const ParticleStore& s = sim.store();
  const SceneGeometry& sc = sim.params().scene;
  const Orifice& o = sc.orifices.at(orifice);
  const double ys = sc.floor_surface();
  const double x_lo = o.left() - 1.5, x_hi = o.right() + 1.5, y_hi = ys + o.width + 2.0;
  // Region grains, in id order (deterministic), and their floor support side.
  std::vector<Index> region;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!s.frozen[i] && s.x[i] >= x_lo && s.x[i] <= x_hi && s.y[i] >= ys - 0.5 && s.y[i] <= y_hi)
      region.push_back(static_cast<Index>(i));
  std::sort(region.begin(), region.end(), [&](Index a, Index b) { return s.id[a] < s.id[b]; });
  auto on_floor = [&](Index i, bool left) {
    const double edge = left ? o.left() : o.right();
    if (left ? s.x[i] < edge : s.x[i] > edge) {
      // Centre over the solid floor: resting if its bottom touches it.
      if (s.y[i] - s.radius[i] <= ys + 1e-3) return true;
    }
    // Leaning on the edge from inside the span (the particle floor's edge grain sits up to
    // one floor-particle diameter outside the nominal edge).
    const double dx = s.x[i] - edge, dy = s.y[i] - ys;
    const double reach = s.radius[i] + 0.1;
    return dx * dx + dy * dy <= reach * reach;
  };
  // Breadth-first search from the left supports; neighbours visited by height, then id.
  const std::size_t n = region.size();
  std::vector<int> prev(n, -2);
  std::queue<int> q;
  for (std::size_t a = 0; a < n; ++a)
    if (on_floor(region[a], true)) {
      prev[a] = -1;
      q.push(static_cast<int>(a));
    }
  int goal = -1;
  while (!q.empty() && goal < 0) {
    const int a = q.front();
    q.pop();
    if (on_floor(region[a], false)) {
      goal = a;
      break;
    }
    std::vector<int> next;
    for (std::size_t b = 0; b < n; ++b)
      if (prev[b] == -2 && touching(s, region[a], region[b])) next.push_back(static_cast<int>(b));
    std::sort(next.begin(), next.end(), [&](int u, int v) {
      const Index iu = region[u], iv = region[v];
      return s.y[iu] != s.y[iv] ? s.y[iu] < s.y[iv] : s.id[iu] < s.id[iv];
    });
    for (int b : next) {
      prev[b] = a;
      q.push(b);
    }
  }
  std::vector<ParticleId> arch;
  for (int a = goal; a >= 0; a = prev[a]) arch.push_back(s.id[region[a]]);
  std::reverse(arch.begin(), arch.end());
  return arch;
}

}  // namespace silodem
