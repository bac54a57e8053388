// Without recirculation, grains that fall out of the grid are taken out of the run (else
// they pile up in the clamped bottom cells); the others go on exactly as if the lost grain
// had never existed, contact history included.
#include <gtest/gtest.h>

#include "simulation.hpp"

namespace silodem {
namespace {

/// Two grains in a grazing, sliding contact (no gravity, no floor), optionally a third just
/// below the grid, falling (it is lost after the first step).
Simulation make(bool with_faller) {
  SimParams p;
  p.scene.width = 20.0;
  p.scene.gravity = false;
  p.scene.floor = false;
  p.scene.orifices = {{15.0, 4.0}};
  p.domain = {0.0, 20.0, 0.0, 20.0};
  p.recirculation.enabled = false;
  p.contact.mu = 0.3;
  ParticleStore s;
  s.add({.id = 1, .x = 5.0, .y = 5.0, .vx = 0.3, .radius = 0.5});
  s.add({.id = 2, .x = 5.6, .y = 5.7999, .vx = -0.3, .radius = 0.5});
  if (with_faller) s.add({.id = 3, .x = 15.0, .y = -1.99999, .vy = -2.0, .radius = 0.5});
  Simulation sim(p, std::move(s));
  sim.setup();
  return sim;
}

TEST(LostGrains, FallenGrainIsRemovedAndTheRestIsUntouched) {
  Simulation with = make(true), without = make(false);
  // 20 steps: the contact (t_c ~ 45 steps) is still on when compared.
  for (int k = 0; k < 20; ++k) {
    with.step();
    without.step();
  }
  ASSERT_EQ(with.lost().size(), 1u);
  EXPECT_EQ(with.lost()[0], 3);
  ASSERT_EQ(with.store().size(), 2u);
  // Bitwise: the removal must not disturb the others (their history survives it).
  for (ParticleId id : {1, 2}) {
    const Index a = with.store().index_of_id()[id], b = without.store().index_of_id()[id];
    EXPECT_EQ(with.store().x[a], without.store().x[b]) << "id " << id;
    EXPECT_EQ(with.store().vx[a], without.store().vx[b]) << "id " << id;
    EXPECT_EQ(with.store().omega[a], without.store().omega[b]) << "id " << id;
  }
  const auto ia = with.store().index_of_id(), ib = without.store().index_of_id();
  const auto ha = with.list().history(ia[1], ia[2]), hb = without.list().history(ib[1], ib[2]);
  EXPECT_NE(hb[0], 0.0) << "the grains must be in sliding or sticking contact for this test";
  EXPECT_EQ(ha, hb);
}

}  // namespace
}  // namespace silodem
