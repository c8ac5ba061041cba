#include "params/ScenarioOptions.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace crawlsim {

namespace {

OptionSpec choice(const char* name, std::vector<std::string> names, const char* default_choice, const char* description) {
  OptionSpec s;
  s.name = name, s.choices = std::move(names), s.default_choice = default_choice, s.description = description;
  return s;
}

}  // namespace

const std::vector<OptionSpec>& scenarioOptions() {
  // seed: a Lua number holds every integer up to 2^53 exactly.
  // step and integrator: the physics' step and scheme (bench/RESULTS.md measures each); the
  // integrator's names are physics/CrawlerSystem.h's (getIntegratorName; a test checks they
  // are the same list, and that PhysicsOptions{} holds these defaults).
  static const std::vector<OptionSpec> specs = {
      {"duration", "s", 0, 3600, true, false, 20, "simulated time of the run", {}, {}},
      {"seed", "", 0, 9007199254740991.0, false, true, 1, "seeds math.random", {}, {}},
      {"log_dt", "s", 0.001, 10, false, false, 0.01, "time between trajectory.csv rows", {}, {}},
      {"step", "s", 1e-5, 0.005, false, false, 0.003, "physics step", {}, {}},
      choice("integrator", {"semi-explicit-euler", "implicit-damping", "implicit-spring-damper", "implicit-contact"},
             "implicit-contact",
             "physics scheme: Simbody's semi-explicit Euler; or the linearly implicit Euler with the damping, or the "
             "damping and stiffness, of contact, servos and stops taken at the step's end; implicit-contact: the "
             "latter with the servos' P gains explicit"),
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
  if (isChoice()) {
    for (std::size_t i = 0; i < choices.size(); ++i)
      s << (i ? ", " : "") << (with_unit ? "" : "`") << choices[i] << (with_unit ? "" : "`");
    return s.str();
  }
  if (integral) s << std::fixed << std::setprecision(0);  // every digit of 2^53 - 1
  s << (min_open ? "(" : "[") << min << ", " << max << "]";
  if (with_unit && !unit.empty()) s << " " << unit;
  return s.str();
}

std::string OptionSpec::defaultText() const {
  if (isChoice()) return default_choice;
  std::ostringstream s;
  s << default_value;
  return s.str();
}

bool OptionSpec::contains(double v) const {
  return !isChoice() && std::isfinite(v) && (min_open ? v > min : v >= min) && v <= max &&
         (!integral || v == std::floor(v));
}

std::string checkOption(const OptionSpec& spec, double value) {
  if (spec.isChoice()) return "must be one of " + spec.rangeText() + " (a string), got a number";
  if (spec.contains(value)) return {};
  std::ostringstream s;
  s << "must be " << (spec.integral ? "an integer" : "a number") << " in " << spec.rangeText() << ", got " << value;
  return s.str();
}

std::string checkOptionChoice(const OptionSpec& spec, const std::string& value) {
  if (!spec.isChoice()) return "must be a number in " + spec.rangeText() + ", got a string";
  for (const auto& c : spec.choices)
    if (c == value) return {};
  return "must be one of " + spec.rangeText() + ", got '" + value + "'";
}

const std::vector<OptionRelation>& scenarioOptionRelations() {
  static const std::vector<OptionRelation> relations = {
      {"step", "log_dt", "trajectory.csv writes a row at the first step at or after each multiple of log_dt: at most one a step"},
  };
  return relations;
}

std::string checkOptionRelations(const std::function<double(const std::string&)>& value) {
  for (const auto& r : scenarioOptionRelations()) {
    const double lo = value(r.lower), hi = value(r.upper);
    if (lo <= hi) continue;
    std::ostringstream s;
    s << r.upper << " = " << hi << " must not be less than " << r.lower << " = " << lo << " (" << r.reason << ")";
    return s.str();
  }
  return {};
}

}  // namespace crawlsim
