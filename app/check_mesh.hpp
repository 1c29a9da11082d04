#pragma once
#include "geometry/mesh_check.hpp"

#include <string>

namespace slosh::app {

struct CheckMeshFlags {
  std::string file;
  double scale = 1.0;
  geometry::MeshCheckOptions options;
  bool json = false;
  std::string repair_out;
  std::string preview_out;  // PNG of the mesh with its problem edges marked; "" = none
};

// Prints the report; returns 0 usable, 1 usable with warnings, 2 not usable.
int check_mesh_command(const CheckMeshFlags& flags);

}  // namespace slosh::app
