#include "particle_store.hpp"

#include <omp.h>

#include <algorithm>
#include <numbers>
#include <stdexcept>
#include <type_traits>

namespace silodem {

double sphere_mass(double radius, double density) {
  return 4.0 * std::numbers::pi / 3.0 * radius * radius * radius * density;
}

namespace {

/// Applies fn to every array of the store, so that one list names them all.
template <class Store, class Fn>
void for_each_array(Store& s, Fn&& fn) {
  fn(s.id);
  fn(s.frozen);
  fn(s.x);
  fn(s.y);
  fn(s.vx);
  fn(s.vy);
  fn(s.omega);
  fn(s.fx);
  fn(s.fy);
  fn(s.torque);
  fn(s.radius);
  fn(s.mass);
  fn(s.inv_mass);
  fn(s.inv_inertia);
  fn(s.wall_sx);
  fn(s.wall_sy);
  fn(s.floor_sx);
  fn(s.floor_sy);
  fn(s.x_build);
  fn(s.y_build);
  fn(s.exited);
}

}  // namespace

ParticleStore::ParticleStore() {
  // The arrays for_each_array names are one StaggeredAllocator family.
  int count = 0, slot = 0;
  for_each_array(*this, [&count](const auto&) { ++count; });
  for_each_array(*this, [&](auto& a) { give_slot(a, slot++, count); });
}

void ParticleStore::reserve(std::size_t n) {
  for_each_array(*this, [n](auto& a) { a.reserve(n); });
}

void ParticleStore::add(const Record& r) {
  if (!(r.radius > 0.0)) throw std::invalid_argument("particle radius must be positive");
  const double m = sphere_mass(r.radius, r.density);
  id.push_back(r.id);
  frozen.push_back(r.frozen ? 1 : 0);
  x.push_back(r.x);
  y.push_back(r.y);
  vx.push_back(r.frozen ? 0.0 : r.vx);
  vy.push_back(r.frozen ? 0.0 : r.vy);
  omega.push_back(r.frozen ? 0.0 : r.omega);
  fx.push_back(0.0);
  fy.push_back(0.0);
  torque.push_back(0.0);
  radius.push_back(r.radius);
  mass.push_back(m);
  // Frozen particles get zero inverse mass and inertia: the integrator then leaves them still.
  inv_mass.push_back(r.frozen ? 0.0 : 1.0 / m);
  inv_inertia.push_back(r.frozen ? 0.0 : 1.0 / (0.4 * m * r.radius * r.radius));
  wall_sx.push_back(0.0);
  wall_sy.push_back(0.0);
  floor_sx.push_back(0.0);
  floor_sy.push_back(0.0);
  x_build.push_back(r.x);
  y_build.push_back(r.y);
  exited.push_back(0);
}

ParticleStore::Record ParticleStore::record(Index i) const {
  Record r;
  r.id = id[i];
  r.x = x[i];
  r.y = y[i];
  r.vx = vx[i];
  r.vy = vy[i];
  r.omega = omega[i];
  r.radius = radius[i];
  r.density = mass[i] / sphere_mass(radius[i], 1.0);
  r.frozen = frozen[i] != 0;
  return r;
}

void ParticleStore::reorder(std::span<const Index> perm, bool parallel) {
  if (perm.size() != size()) throw std::invalid_argument("reorder: permutation size mismatch");
  // The threads take the arrays in turn, each gathered into a fresh one that replaces it
  // (one at a time per thread: a whole second store at once cost 5x in fresh pages).
#pragma omp parallel if (parallel)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    int next = 0;
    for_each_array(*this, [&](auto& a) {
      if (next++ % nt != t) return;
      std::remove_reference_t<decltype(a)> out(a.size(), a.get_allocator());
      for (std::size_t k = 0; k < perm.size(); ++k) out[k] = a[perm[k]];
      a.swap(out);
    });
  }
}

void ParticleStore::remove_if(std::span<const std::uint8_t> drop) {
  if (drop.size() != size()) throw std::invalid_argument("remove_if: mask size mismatch");
  for_each_array(*this, [drop](auto& a) {
    std::size_t w = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (!drop[k]) a[w++] = a[k];
    a.resize(w);
  });
}

std::vector<Index> ParticleStore::index_of_id() const {
  std::vector<Index> map(static_cast<std::size_t>(max_id() + 1), -1);
  for (std::size_t i = 0; i < size(); ++i) map[id[i]] = static_cast<Index>(i);
  return map;
}

ParticleId ParticleStore::max_id() const {
  return id.empty() ? -1 : *std::max_element(id.begin(), id.end());
}

std::size_t ParticleStore::mobile_count() const {
  return static_cast<std::size_t>(std::count(frozen.begin(), frozen.end(), 0));
}

std::size_t ParticleStore::bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t total = b(id) + b(frozen) + b(exited);
  for (const auto* a : {&x, &y, &vx, &vy, &omega, &fx, &fy, &torque, &radius, &mass, &inv_mass,
                        &inv_inertia, &wall_sx, &wall_sy, &floor_sx, &floor_sy, &x_build, &y_build})
    total += b(*a);
  return total;
}

}  // namespace silodem
