#pragma once
#include <algorithm>
#include <cmath>

namespace silodem {

/// Uniform 2-D cell grid whose cells are grouped into rectangular blocks.
///
/// Cells are numbered block-major (blocks column by column, cells row by row inside a block),
/// so a stable sort by cell key groups every block's particles contiguously. Coordinates
/// outside the grid are clamped to the edge cells: clamping keeps neighbouring points in
/// neighbouring cells, so no contact is lost.
struct CellGrid {
  double x_lo = 0, y_lo = 0, cell = 1;
  int ncx = 1, ncy = 1;
  int block_w = 1, block_h = 1;  // cells per block (block_h = ncy: full-height columns)
  int nbx = 1, nby = 1;

  /// Grid over [x_lo, x_hi] x [y_lo, y_hi] with cells no smaller than min_cell.
  /// block_h_cells <= 0 means blocks span the full height.
  static CellGrid make(double x_lo, double x_hi, double y_lo, double y_hi, double min_cell,
                       int block_w_cells, int block_h_cells);

  int num_cells() const { return ncx * ncy; }
  int num_blocks() const { return nbx * nby; }
  // A NaN coordinate goes to cell 0 (the caller reports it): never an out-of-range index.
  int clamp_cx(double x) const {
    const double c = std::floor((x - x_lo) / cell);
    return !(c >= 0) ? 0 : (c >= ncx ? ncx - 1 : static_cast<int>(c));
  }
  int clamp_cy(double y) const {
    const double c = std::floor((y - y_lo) / cell);
    return !(c >= 0) ? 0 : (c >= ncy ? ncy - 1 : static_cast<int>(c));
  }
  int block_index(int bx, int by) const { return bx * nby + by; }
  /// Block-major key of cell (cx, cy).
  int cell_key(int cx, int cy) const {
    const int bx = cx / block_w, by = cy / block_h;
    const int bw = std::min(block_w, ncx - bx * block_w);
    return bx * block_w * ncy + by * block_h * bw + (cy - by * block_h) * bw + (cx - bx * block_w);
  }
  /// First cell key of block b (keys of block b are [first_key(b), first_key(b + 1))).
  int first_key(int b) const {
    if (b >= num_blocks()) return num_cells();
    const int bx = b / nby, by = b % nby;
    return cell_key(bx * block_w, by * block_h);
  }
  /// Colour of a block: blocks of one colour never write the same particle, given the
  /// half stencil {same, E, NE, SE, N} (writes span 2 block columns and 3 block rows).
  int colour_of(int b) const {
    const int bx = b / nby, by = b % nby;
    return (bx % 2) + 2 * (by % 3);
  }
  static constexpr int kNumColours = 6;
};

}  // namespace silodem
