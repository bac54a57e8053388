#pragma once
#include <vector>

namespace silodem {

/// An opening in the floor: centre x and width (both in d).
struct Orifice {
  double centre = 0;
  double width = 0;
  double left() const { return centre - 0.5 * width; }
  double right() const { return centre + 0.5 * width; }
  bool spans(double x) const { return x > left() && x < right(); }
};

/// How the floor is modelled.
enum class FloorModel { kParticles, kAnalytic };

/// The static parts of the scene: side walls, floor, orifices and gravity, each switchable.
struct SceneGeometry {
  double width = 90.0;       // side walls at x = 0 and x = width
  bool walls = true;
  bool gravity = true;
  double g = 1.0;            // along -y
  bool floor = true;
  FloorModel floor_model = FloorModel::kParticles;
  double floor_y = 5.0;      // centre line of the frozen floor particles
  double floor_particle_diameter = 0.1;
  std::vector<Orifice> orifices;

  /// Height of the floor's top surface (grains rest on it).
  double floor_surface() const { return floor_y + 0.5 * floor_particle_diameter; }
  /// Index of the orifice whose span holds x, or -1.
  int orifice_at(double x) const {
    for (int k = 0; k < static_cast<int>(orifices.size()); ++k)
      if (orifices[k].spans(x)) return k;
    return -1;
  }
};

}  // namespace silodem
