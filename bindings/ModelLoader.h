#pragma once
// Reads a robot model table file (models/*.lua) into a validated RobotModel.
#include <stdexcept>
#include <string>

#include "model/RobotModel.h"

namespace crawlsim {

// Invalid model file: the message names the file and the field.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

RobotModel loadRobotModel(const std::string& path);

// Checks the physical sense of a model (positive masses, min <= max, ...); throws ModelError.
void validateRobotModel(const RobotModel& model);

}  // namespace crawlsim
