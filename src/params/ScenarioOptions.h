#pragma once
// The options of scenario{} fixed for a run (duration, seed, log_dt, step, integrator):
// kind, unit, range or choices, and default in one table, which scenario{}'s checks, the
// command line's --duration and --seed, sweep{}'s duration and the docs check read; and the
// relations two of them must keep (log_dt >= step). This table is the one place of their
// defaults (bindings' ScenarioConfig starts from it). They are fixed for a run, so they are
// not live parameters (ParamRegistry.h): no Lua table, no trajectory.csv column.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace crawlsim {

struct OptionSpec {
  std::string name;        // the scenario{} field
  std::string unit;
  double min = 0, max = 0;
  bool min_open = false;   // (min, max] instead of [min, max]
  bool integral = false;   // a whole number
  double default_value = 0;
  std::string description;
  // An enumerated option: one of these names (a string; no unit, range or default_value).
  std::vector<std::string> choices;
  std::string default_choice;

  bool isChoice() const { return !choices.empty(); }
  // "number", "integer" or "name": the option's type as the docs table writes it.
  const char* typeName() const { return isChoice() ? "name" : integral ? "integer" : "number"; }
  // "(0, 3600] s": the range as messages write it (the docs' table: without the unit);
  // for an enumerated option its names, "`a`, `b`" in the docs' form.
  std::string rangeText(bool with_unit = true) const;
  std::string defaultText() const;  // "20", "semi-explicit-euler"
  bool contains(double v) const;
};

const std::vector<OptionSpec>& scenarioOptions();
// The option of that name; std::logic_error for a name the table lacks (a bug, not input).
const OptionSpec& scenarioOption(std::string_view name);
// "" or what is wrong, without the field's name ("must be in (0, 3600] s, got 5000").
std::string checkOption(const OptionSpec& spec, double value);
// The same for an enumerated option ("must be one of a, b, c, got 'x'"); the caller adds the
// nearest name (bindings' nearestName).
std::string checkOptionChoice(const OptionSpec& spec, const std::string& value);

// lower <= upper between two numeric options, with what breaking it would mean.
struct OptionRelation {
  std::string lower, upper;
  std::string reason;
};
const std::vector<OptionRelation>& scenarioOptionRelations();
// "" or a message naming both fields of the first broken relation; value(name) gives the
// numeric option's value as configured.
std::string checkOptionRelations(const std::function<double(const std::string&)>& value);

}  // namespace crawlsim
