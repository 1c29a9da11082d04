#pragma once
#include "scene/scene.hpp"

#include <string>

namespace slosh::app {

struct RunFlags {
  std::string out_dir;
  bool quiet = false;
  bool trace = false;  // one line per step on stderr
  bool render = false;  // also RUN/render/frame-NNNNNN.png per frame (render/, README "Rendering")
};

// Runs a scene to its end time, writing the run folder. Returns the exit status:
// 0 completed, 3 stopped early (particle lost, NaN, interrupted); the summary says why.
int run_scene(const scene::Scene& scene, const RunFlags& flags);

}  // namespace slosh::app
