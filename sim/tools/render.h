// sim/tools/render.h — pictures of the arm scene for people: docs, debugging, sanity checks.
// A software rasteriser draws every body as flat-shaded boxes (the links as boxes between
// joint origins, the palm and finger pads and cubes at their collision sizes, the table, a
// stand-in for base/torso/head) in perspective from the far side of the table, with a
// z-buffer and 2× supersampling. Not physics: nothing here feeds back into a simulation.
#pragma once

#include <vector>

#include "sim/arm/fetch_arm.h"
#include "sim/tools/png_writer.h"

namespace im3hrl::sim::tools {

struct RenderOptions {
  int width = 400;
  int height = 300;
  int supersample = 2;
  double eye_m[3] = {1.95, 0.05, 0.95};  // camera position: across the table, to the right
  double target_m[3] = {1.22, 0.76, 0.57};
  double field_of_view_deg = 40;
};

// One frame of `state` (uses the arm's scratch state, hence non-const `arm`).
RgbImage RenderFrame(arm::FetchArm& arm, const arm::ArmState& state,
                     const RenderOptions& options = {});

// The frames in rows of `columns`, separated by 2-pixel white gaps.
RgbImage ContactSheet(const std::vector<RgbImage>& frames, int columns);

}  // namespace im3hrl::sim::tools
