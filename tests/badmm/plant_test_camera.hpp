#pragma once
// The small camera the tests of this folder render with: 32 x 32 pixels, the default scene's
// field of view (fx scaled from 200 pixels' 260).
#include "sim/plant.hpp"

namespace gpsplace::host::test {

inline sim::PlantConfig small_camera_plant_config() {
  sim::PlantConfig pc;
  pc.camera.width = 32;
  pc.camera.height = 32;
  pc.camera.fx = pc.camera.fy = 41.6;
  pc.camera.cx = pc.camera.cy = 16.0;
  return pc;
}

}  // namespace gpsplace::host::test
