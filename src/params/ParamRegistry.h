#pragma once
// One registry of every live tunable: name, group, unit, range and help. The Lua tables
// (cpg.*, discrete.*, ...), validation, params() and the logs all read it.
#include <string>
#include <string_view>
#include <vector>

#include "control/Parameters.h"

namespace crawlsim {

struct ParamSpec {
  std::string group;        // "cpg", "gait", "discrete", "decision"
  std::string name;         // field name inside the group
  std::string unit;
  double min = 0, max = 0;  // valid closed range
  std::string description;
  double& (*ref)(ControllerParams&);
  bool integral = false;    // 0/1 switches

  std::string fullName() const { return group + "." + name; }
};

const std::vector<ParamSpec>& paramRegistry();
std::vector<std::string> paramGroups();
const ParamSpec* findParam(std::string_view group, std::string_view name);
std::vector<std::string> paramNames(std::string_view group);

// A relation between two live parameters that their ranges cannot say: lower <= upper.
struct ParamRelation {
  std::string lower, upper;  // full names, "decision.reach_window_start"
  std::string reason;        // what breaking it would mean
};
const std::vector<ParamRelation>& paramRelations();

// The range check alone: "" or a message naming the field and its valid range.
std::string checkParamValue(const ParamSpec& spec, double value);
// "" when p keeps every relation, else a message naming both fields of the first broken one.
std::string checkParamRelations(const ControllerParams& p);

// Validates (range, then the relations of this field with the others as they are now)
// then writes; returns "" or a message naming the field(s) and what is valid.
std::string setParam(ControllerParams& p, const ParamSpec& spec, double value);

}  // namespace crawlsim
