#pragma once
#include <cstddef>

#include "aligned_vector.hpp"

namespace silodem {

/// Interleaved copies of what the pair kernel reads by particle index: (x, y) and
/// (vx, vy, omega, 0) of each particle. One 16- or 32-byte load per particle then replaces
/// one 8-lane gather per field, which costs about 2.5 times as much here
/// (bench/indexed_load_bench.cpp).
///
/// Scratch, not state: the store's arrays are the truth. Every kick-drift rewrites the copies
/// of the particles it moves, and the phase-by-phase pair pass rewrites them all before it
/// reads them, so no other write to the store can leave a stale copy in use.
struct KinematicsPack {
  AlignedVector<double> xy;  // 2 per particle
  AlignedVector<double> vw;  // 4 per particle (the fourth is padding, kept 0)

  std::size_t size() const { return xy.size() / 2; }
  void resize(std::size_t n) {
    xy.resize(2 * n);
    vw.resize(4 * n);
  }
  void set(std::size_t i, double x, double y, double vx, double vy, double w) {
    xy[2 * i] = x;
    xy[2 * i + 1] = y;
    vw[4 * i] = vx;
    vw[4 * i + 1] = vy;
    vw[4 * i + 2] = w;
  }
  std::size_t bytes() const { return (xy.capacity() + vw.capacity()) * sizeof(double); }
};

}  // namespace silodem
