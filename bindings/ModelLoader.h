#pragma once
// Reads a robot model table file (models/*.lua) into a validated RobotModel.
#include <stdexcept>
#include <string>

#include "model/ModelError.h"
#include "model/RobotModel.h"

namespace crawlsim {


RobotModel loadRobotModel(const std::string& path);

// Checks the physical sense of a model (positive masses, min <= max, ...); throws ModelError.
void validateRobotModel(const RobotModel& model);

}  // namespace crawlsim
