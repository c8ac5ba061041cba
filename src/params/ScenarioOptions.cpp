#include "params/ScenarioOptions.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace crawlsim {

const std::vector<OptionSpec>& scenarioOptions() {
  // seed: a Lua number holds every integer up to 2^53 exactly.
  static const std::vector<OptionSpec> specs = {
      {"duration", "s", 0, 3600, true, false, 20, "simulated time of the run"},
      {"seed", "", 0, 9007199254740991.0, false, true, 1, "seeds math.random"},
      {"log_dt", "s", 0.001, 10, false, false, 0.01, "time between trajectory.csv rows"},
      {"step", "s", 1e-5, 0.005, false, false, 0.002, "physics step"},
  };
  return specs;
}

const OptionSpec& scenarioOption(std::string_view name) {
  for (const auto& s : scenarioOptions())
    if (s.name == name) return s;
  throw std::logic_error("no scenario option '" + std::string(name) + "'");
}

std::string OptionSpec::rangeText(bool with_unit) const {
  std::ostringstream s;
  if (integral) s << std::fixed << std::setprecision(0);  // every digit of 2^53 - 1
  s << (min_open ? "(" : "[") << min << ", " << max << "]";
  if (with_unit && !unit.empty()) s << " " << unit;
  return s.str();
}

bool OptionSpec::contains(double v) const {
  return std::isfinite(v) && (min_open ? v > min : v >= min) && v <= max && (!integral || v == std::floor(v));
}

std::string checkOption(const OptionSpec& spec, double value) {
  if (spec.contains(value)) return {};
  std::ostringstream s;
  s << "must be " << (spec.integral ? "an integer" : "a number") << " in " << spec.rangeText() << ", got " << value;
  return s.str();
}

}  // namespace crawlsim
