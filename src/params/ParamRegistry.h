#pragma once
// One registry of every live tunable: name, group, kind, unit, range and help. The Lua
// tables (cpg.*, discrete.*, ...), validation, params(), help(), the docs table and the logs
// all read it. A parameter is a number (with a unit and a closed range) or a boolean (an
// on/off switch: Lua true/false; a number is refused for it, and a boolean for a number).
#include <string>
#include <string_view>
#include <vector>

#include "control/Parameters.h"

namespace crawlsim {

enum class ParamKind { Number, Boolean };

struct ParamSpec {
  std::string group;        // "cpg", "gait", "discrete", "decision", "heading", "planner"
  std::string name;         // field name inside the group
  ParamKind kind = ParamKind::Number;
  std::string unit;         // numbers only
  double min = 0, max = 0;  // valid closed range (numbers only)
  std::string description;
  double& (*ref)(ControllerParams&) = nullptr;  // the field of a number
  bool& (*flag)(ControllerParams&) = nullptr;   // the field of a boolean

  std::string fullName() const { return group + "." + name; }
  bool isBoolean() const { return kind == ParamKind::Boolean; }
  // "number" or "boolean", as messages, help() and the docs table write it.
  const char* typeName() const { return isBoolean() ? "boolean" : "number"; }
};

const std::vector<ParamSpec>& paramRegistry();
std::vector<std::string> paramGroups();
const ParamSpec* findParam(std::string_view group, std::string_view name);
std::vector<std::string> paramNames(std::string_view group);

// The value as a number, for the logs (trajectory.csv) and sweep grouping: a boolean as 0/1.
double getParamAsNumber(const ParamSpec& spec, const ControllerParams& p);
bool getParamFlag(const ParamSpec& spec, const ControllerParams& p);  // a boolean's value
// The value as Lua would write it: "true", "0.3".
std::string formatParamValue(const ParamSpec& spec, const ControllerParams& p);
// Every registered field equal (the parameters a plain crawl or a branch depends on).
bool sameParams(const ControllerParams& a, const ControllerParams& b);

// A relation between two live parameters that their ranges cannot say: lower <= upper
// (both numbers).
struct ParamRelation {
  std::string lower, upper;  // full names, "decision.reach_window_start"
  std::string reason;        // what breaking it would mean
};
const std::vector<ParamRelation>& paramRelations();

// The kind and range check alone: "" or a message naming the field and what is valid.
// A number given to a boolean (or the reverse) is refused, naming the parameter.
std::string checkParamValue(const ParamSpec& spec, double value);
std::string checkParamValue(const ParamSpec& spec, bool value);
// "" when p keeps every relation, else a message naming both fields of the first broken one.
std::string checkParamRelations(const ControllerParams& p);

// Validates (kind and range, then the relations of this field with the others as they are
// now) then writes; returns "" or a message naming the field(s) and what is valid.
// (setParam(p, spec, 1) does not compile: say 1.0, or true.)
std::string setParam(ControllerParams& p, const ParamSpec& spec, double value);
std::string setParam(ControllerParams& p, const ParamSpec& spec, bool value);

}  // namespace crawlsim
