#pragma once
#include <span>
#include <vector>

#include "cell_grid.hpp"
#include "types.hpp"

namespace silodem {

/// Particles binned into cells by a stable counting sort (count, scan, place; no atomics).
struct CellSort {
  std::vector<int> key;          // cell key of each storage index
  std::vector<Index> cell_begin; // positions of cell k are [cell_begin[k], cell_begin[k + 1])
  std::vector<Index> order;      // storage index at each sorted position
  bool has_nonfinite = false;    // a coordinate was NaN or infinite

  /// Bins positions (x[i], y[i]); order inside a cell is increasing storage index.
  /// `parallel`: whether the keying may use the OpenMP team.
  void build(const CellGrid& grid, std::span<const double> x, std::span<const double> y,
             bool parallel = true);
};

}  // namespace silodem
