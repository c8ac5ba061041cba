#pragma once
// crawlsim model-info FILE.urdf: reads a URDF, builds its multibody and reports what it
// holds (mass, dof, bodies after merging fixed joints, joints with limits). Exit 2 with the
// reader's FILE:LINE message on a malformed file.
#include <string>

namespace crawlsim {

struct ModelInfoRequest {
  std::string file;
  bool joints = false;  // also list every movable joint
};

int runModelInfo(const ModelInfoRequest& request);

}  // namespace crawlsim
