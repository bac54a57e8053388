#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

#include "cell_grid.hpp"
#include "cell_sort.hpp"
#include "default_init_vector.hpp"
#include "particle_store.hpp"

namespace silodem {

/// A cell's particles and those of its half stencil's cells, copied side by side so that a
/// row's distance tests run over contiguous numbers without a branch each (one scratch per
/// thread, reused from cell to cell and block to block).
struct StencilBuffer {
  DefaultInitVector<Index> index;
  DefaultInitVector<double> x, y, radius;
  DefaultInitVector<std::uint8_t> frozen;

  /// Room for at least n slots in every array.
  void make_room(std::size_t n) {
    if (index.size() >= n) return;
    index.resize(n);
    x.resize(n);
    y.resize(n);
    radius.resize(n);
    frozen.resize(n);
  }
};

/// The Verlet-list candidates of block b in the list's fixed order: rows by sorted position;
/// in a row, the same cell's later positions, then the E, NE, SE and N cells' particles.
/// Appends each partner's storage index to `partners` and sets count[p] for each row p of
/// the block. A pair is a candidate when its centres are within R_i + R_j + skin and not
/// both particles are frozen.
void find_block_candidates(const CellGrid& g, const CellSort& cells, const ParticleStore& s,
                           double skin, int b, DefaultInitVector<Index>& partners,
                           std::span<Index> count, StencilBuffer& scratch);

}  // namespace silodem
