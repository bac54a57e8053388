#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "staggered_allocator.hpp"
#include "types.hpp"

namespace silodem {

/// Structure-of-arrays particle store.
///
/// Invalidation rule: every span or raw pointer obtained from the store is invalidated by
/// resize(), add(), remove_if() and reorder(); Index values are invalidated by reorder() and
/// remove_if(). Permanent ids never change; use them to refer to a particle across those calls.
class ParticleStore {
 public:
  /// One particle's full state, for insertion and inspection (not used in kernels).
  struct Record {
    ParticleId id = 0;
    double x = 0, y = 0, vx = 0, vy = 0, omega = 0;
    double radius = 0.5;
    double density = 1.0;
    bool frozen = false;
  };

  /// Every array in its own slot of one StaggeredAllocator family (none shares its low
  /// address bits with another).
  ParticleStore();

  std::size_t size() const { return id.size(); }
  void reserve(std::size_t n);
  /// Appends a particle; mass and inertia follow from radius and density (sphere, I = 0.4 m R^2).
  void add(const Record& r);
  Record record(Index i) const;
  /// Permutes every array: new position k holds old particle perm[k]; `parallel`: on the
  /// team of an OpenMP parallel region started here (the same result).
  void reorder(std::span<const Index> perm, bool parallel = false);
  /// Removes particles for which drop[i] is true, keeping the order of the others.
  void remove_if(std::span<const std::uint8_t> drop);
  /// Storage index of every id (dense map; -1 for absent ids).
  std::vector<Index> index_of_id() const;
  ParticleId max_id() const;
  std::size_t mobile_count() const;
  /// Bytes held by the arrays (capacities).
  std::size_t bytes() const;

  // Identity and kind.
  StaggeredVector<ParticleId> id;
  StaggeredVector<std::uint8_t> frozen;
  // Kinematics.
  StaggeredVector<double> x, y, vx, vy, omega;
  // Accumulated force and z-torque.
  StaggeredVector<double> fx, fy, torque;
  // Constant per-particle properties (inverse mass and inertia are 0 for frozen particles).
  StaggeredVector<double> radius, mass, inv_mass, inv_inertia;
  // Tangential history of the contact with the side walls and with the analytic floor.
  StaggeredVector<double> wall_sx, wall_sy, floor_sx, floor_sy;
  // Position at the last neighbour-list build (for the skin/2 displacement check).
  StaggeredVector<double> x_build, y_build;
  // Set when the grain's centre has passed below the floor inside an orifice.
  StaggeredVector<std::uint8_t> exited;
};

/// Sphere mass pi d^3 rho / 6 (LAMMPS atom_style sphere in 2-D with `density`).
double sphere_mass(double radius, double density);

}  // namespace silodem
