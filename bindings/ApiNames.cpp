#include "ApiNames.h"

#include <stdexcept>

namespace crawlsim {

const std::vector<ApiName>& apiNames() {
  static const std::vector<ApiName> names = {
      {"scenario", "scenario{ name=, duration=, seed=, model=, log_dt=, step=, integrator= }", "the run's settings (at the top level)"},
      {"mark", "mark{ id=, x=, y=, radius=0.03, hand=, from=0 }", "a mark to put a hand on (m, ground frame), in the run from time from (s)"},
      {"remove_mark", "remove_mark(id) -> boolean", "makes a mark inactive"},
      {"natural_landing", "natural_landing(hand [, after=0]) -> x, y, t", "where a plain crawl of this scenario first puts that hand (\"left\"/\"right\") down after `after` s"},
      {"at", "at(t, fn)", "fn() once when simulated time reaches t (s)"},
      {"every", "every(dt, fn)", "fn() every dt seconds from now"},
      {"on", "on(event, fn)", "fn(...) at each event: stance, swing, reach_start, touchdown, reached, released, skipped_unsafe, missed, fall"},
      {"cpg", "cpg.NAME [= value]", "the rhythmic primitive's live parameters (eqs. 1-4)"},
      {"gait", "gait.NAME [= value]", "how the oscillators drive the joints and lift the hands"},
      {"discrete", "discrete.NAME [= value]", "the discrete primitive's live parameters (eq. 5)"},
      {"decision", "decision.NAME [= value]", "the decision layer's live parameters (numbers; the on/off switches true or false)"},
      {"heading", "heading.NAME [= value]", "the heading hold: target, gain, steering limits"},
      {"planner", "planner.NAME [= value]", "the step planner that adapts the gait before a mark"},
      {"rules", "rules.NAME = fn | nil", "replace a decision rule: can_start_reach, choose_hand, is_reachable, release"},
      {"expect", "expect.KIND(...)", "claims checked at the end of the run"},
      {"expect.reached", "expect.reached(id [, max_error_m])", "the mark is reached within max_error (default 0.03 m)"},
      {"expect.no_fall", "expect.no_fall()", "the robot does not fall"},
      {"expect.speed_at_least", "expect.speed_at_least(mps)", "mean speed over the run"},
      {"expect.distance_at_least", "expect.distance_at_least(m)", "distance along the initial heading"},
      {"expect.that", "expect.that(text, fn)", "fn() returns true at the end of the run"},
      {"sim", "sim.NAME", "the running simulation (read-only)"},
      {"sim.time", "sim.time", "simulated time (s)"},
      {"sim.torso", "sim.torso() -> {x, y, z}", "torso position (m)"},
      {"sim.limb", "sim.limb(name) -> {x, y, phase, stance}", "a limb's oscillator: left_arm, right_arm, left_leg, right_leg"},
      {"sim.hand", "sim.hand(name) -> {x, y, z, contact, force}", "a hand's contact centre, contact and normal force"},
      {"sim.mark", "sim.mark(id) -> table | nil", "a mark and what became of it"},
      {"sim.fell", "sim.fell() -> boolean", "the robot fell"},
      {"sim.distance", "sim.distance() -> m", "torso displacement along the initial heading"},
      {"sim.events", "sim.events() -> array", "every reach event so far"},
      {"sim.step", "sim.step([seconds])", "advance the simulation (events and timers fire)", true},
      {"sim.pause", "sim.pause()", "stop the real-time clock", true},
      {"sim.resume", "sim.resume()", "restart the real-time clock", true},
      {"sim.speed", "sim.speed([factor]) -> factor", "simulated seconds per wall second", true},
      {"sim.reset", "sim.reset()", "back to the scenario's start (parameters, marks, timers, t = 0)", true},
      {"sim.joint", "sim.joint(name) -> {target, angle, rhythmic, discrete}", "an actuated joint (rad)", true},
      {"params", "params()", "every live parameter with its value, range and unit", true},
      {"expectations", "expectations()", "checks every expect.* claim now and prints the report", true},
      {"help", "help([name])", "this list, or one name's call form and help", true},
      {"quit", "quit()", "leave the REPL (Ctrl-D too)", true},
  };
  return names;
}

std::vector<std::string> apiMembers(std::string_view table, bool with_repl) {
  std::vector<std::string> out;
  for (const auto& n : apiNames()) {
    if (n.repl_only && !with_repl) continue;
    if (n.name.size() > table.size() + 1 && n.name.substr(0, table.size()) == table && n.name[table.size()] == '.')
      out.emplace_back(n.name.substr(table.size() + 1));
  }
  return out;
}

const ApiName* findApiName(std::string_view name) {
  for (const auto& n : apiNames())
    if (n.name == name) return &n;
  return nullptr;
}

void requireApiName(const std::string& name) {
  if (!findApiName(name)) throw std::logic_error("scenario API name '" + name + "' is missing from bindings/ApiNames.cpp");
}

}  // namespace crawlsim
