#pragma once
// The numeric options of scenario{} (duration, seed, log_dt, step): unit, range and
// default in one table, which scenario{}'s checks, the command line's --duration and
// --seed, sweep{}'s duration and the docs check read. They are fixed for a run, so they
// are not live parameters (ParamRegistry.h): no Lua table, no trajectory.csv column.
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

  // "(0, 3600] s": the range as messages write it (the docs' table: without the unit).
  std::string rangeText(bool with_unit = true) const;
  bool contains(double v) const;
};

const std::vector<OptionSpec>& scenarioOptions();
// The option of that name; std::logic_error for a name the table lacks (a bug, not input).
const OptionSpec& scenarioOption(std::string_view name);
// "" or what is wrong, without the field's name ("must be in (0, 3600] s, got 5000").
std::string checkOption(const OptionSpec& spec, double value);

}  // namespace crawlsim
