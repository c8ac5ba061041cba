#pragma once
// Reads a URDF file into a UrdfModel: links, inertias, joint origins, axes and limits, with
// fixed joints merged into their parent body. Errors are ModelError "FILE:LINE: <element
// name='...'>: what is wrong" (tinyxml2 keeps every element's line).
#include <string>

#include "model/ModelError.h"
#include "model/UrdfModel.h"

namespace crawlsim {

UrdfModel readUrdfFile(const std::string& path);

// The URDF rotation of roll-pitch-yaw angles: Rz(yaw) * Ry(pitch) * Rx(roll).
Eigen::Matrix3d calcUrdfRotation(const Eigen::Vector3d& rpy);

}  // namespace crawlsim
