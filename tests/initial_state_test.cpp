// Initial states from LAMMPS data files: a file that carries a frozen particle floor cannot be
// combined with the analytic floor (the run would have two floors).
#include <gtest/gtest.h>

#include "config.hpp"
#include "scene_builder.hpp"

namespace silodem {
namespace {

Config reference_config() {
  Config c = load_config(std::string(SILODEM_SOURCE_DIR) + "/configs/reference/lammps_w40_mu0.1.toml");
  return c;
}

TEST(InitialState, ParticleFloorFileWithAnalyticFloorIsRefused) {
  Config c = reference_config();
  c.floor.model = FloorModel::kAnalytic;
  try {
    make_initial_state(c);
    FAIL() << "two floors were accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("floor.model"), std::string::npos) << m;
    EXPECT_NE(m.find("778 frozen particles"), std::string::npos) << m;
    EXPECT_NE(m.find("settled_w40_mu0.1.data"), std::string::npos) << m;
  }
}

TEST(InitialState, ParticleFloorFileWithParticleFloorLoads) {
  const InitialState st = make_initial_state(reference_config());
  EXPECT_EQ(st.store.size(), 7162u);
  EXPECT_EQ(st.store.mobile_count(), 6384u);
}

}  // namespace
}  // namespace silodem
