#pragma once
// Reads a robot model table file (models/*.lua) into a validated RobotModel.
#include <stdexcept>
#include <string>
#include <vector>

#include "model/ModelError.h"
#include "model/RobotModel.h"

namespace crawlsim {


RobotModel loadRobotModel(const std::string& path);

// The model names `scenario{ model = NAME }` can select: the stems of models/*.lua in the
// folders a bare name is looked up in (the scenario's ../models, ./models, the installed
// models/), sorted, each once.
std::vector<std::string> listModelNames(const std::string& scenario_file);
// Empty if `model` is a path (holds '/' or ends in .lua: the loader reports a missing file)
// or one of listModelNames(); otherwise why not, with the nearest name and the list.
std::string checkModelName(const std::string& model, const std::string& scenario_file);

// Checks the physical sense of a model (positive masses, min <= max, ...); throws ModelError.
void validateRobotModel(const RobotModel& model);

}  // namespace crawlsim
