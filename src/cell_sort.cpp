#include "cell_sort.hpp"

#include <cmath>

namespace silodem {

void CellSort::build(const CellGrid& grid, std::span<const double> x, std::span<const double> y,
                     bool parallel) {
  const std::size_t n = x.size();
  key.resize(n);
  bool bad = false;
  // Key.
#pragma omp parallel for schedule(static) reduction(|| : bad) if (parallel)
  for (std::size_t i = 0; i < n; ++i) {
    bad = bad || !std::isfinite(x[i]) || !std::isfinite(y[i]);
    key[i] = grid.cell_key(grid.clamp_cx(x[i]), grid.clamp_cy(y[i]));
  }
  has_nonfinite = bad;
  // Count.
  cell_begin.assign(static_cast<std::size_t>(grid.num_cells()) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_begin[key[i] + 1];
  // Scan.
  for (std::size_t k = 1; k < cell_begin.size(); ++k) cell_begin[k] += cell_begin[k - 1];
  // Place.
  order.resize(n);
  std::vector<Index> fill(cell_begin.begin(), cell_begin.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order[fill[key[i]]++] = static_cast<Index>(i);
}

}  // namespace silodem
