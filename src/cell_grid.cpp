#include "cell_grid.hpp"

#include <stdexcept>

namespace silodem {

CellGrid CellGrid::make(double x_lo, double x_hi, double y_lo, double y_hi, double min_cell,
                        int block_w_cells, int block_h_cells) {
  if (!(min_cell > 0) || !(x_hi > x_lo) || !(y_hi > y_lo))
    throw std::invalid_argument("CellGrid: empty domain or non-positive cell size");
  CellGrid g;
  g.x_lo = x_lo;
  g.y_lo = y_lo;
  // Whole cells of at least min_cell across the width; the height is covered by ceil.
  g.ncx = std::max(1, static_cast<int>(std::floor((x_hi - x_lo) / min_cell)));
  g.cell = (x_hi - x_lo) / g.ncx;
  if (g.cell < min_cell) g.cell = min_cell;
  g.ncy = std::max(1, static_cast<int>(std::ceil((y_hi - y_lo) / g.cell)));
  g.block_w = std::clamp(block_w_cells, 1, g.ncx);
  g.block_h = block_h_cells <= 0 ? g.ncy : std::clamp(block_h_cells, 1, g.ncy);
  g.nbx = (g.ncx + g.block_w - 1) / g.block_w;
  g.nby = (g.ncy + g.block_h - 1) / g.block_h;
  return g;
}

}  // namespace silodem
