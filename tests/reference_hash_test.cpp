// The reference scene's state hash after 3000 steps, pinned. The pair pass has three paths
// chosen at build time (AVX-512, AVX2, scalar loops), written to give the same bits; each
// path built by g++ 12 gave these hashes, and clang 14 the frictional one (bench/RESULTS.md),
// so a change to any path's arithmetic or order shows here on whichever machine runs the tests. A change meant to alter
// the bits updates the two constants, and says so in CHANGELOG.md.
#include <gtest/gtest.h>

#include "../bench/bench_scene.hpp"
#include "state_hash.hpp"

namespace silodem {
namespace {

std::string hash_after(Simulation sim, Step steps) {
  sim.setup();
  sim.advance(steps, [] { return true; });
  return hash_hex(state_hash(sim.store(), sim.list(), sim.step_count()));
}

TEST(ReferenceHash, FrictionalSceneAfter3000Steps) {
  EXPECT_EQ(hash_after(bench::tiled_reference(1), 3000), "623e4884f87ce4ce");
}

TEST(ReferenceHash, FrictionlessSceneAfter3000Steps) {
  EXPECT_EQ(hash_after(bench::tiled_reference(1, 2, 0, 0.2, false, 0.0), 3000),
            "f27d5a43a0dc0eb0");
}

}  // namespace
}  // namespace silodem
