#include "sim/RunSummary.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "sim/Simulation.h"

namespace crawlsim {

std::string describeMiss(const Simulation& sim, const Mark& mk) {
  if (mk.reached) return "";
  std::string r = explainMiss(mk, sim.controller().params().decision.reach_distance);
  if (sim.metrics().fell() && !mk.passed && mk.miss.empty()) r = "the robot fell first (" + r + ")";
  return r;
}

void writeRunSummary(const std::string& path, const Simulation& sim, const RunSummaryInfo& info) {
  using nlohmann::ordered_json;
  const auto& m = sim.metrics();
  ordered_json j;
  j["scenario"] = info.scenario;
  j["seed"] = info.seed;
  // The robot as loaded: mass summed over its bodies, dof = the multibody's mobilities.
  j["model"] = {{"name", sim.model().name},
                {"source", sim.model().source_file},
                {"mass_kg", sim.model().totalMass()},
                {"dof", sim.physicsDof()}};
  // How the physics stepped (scenario{ step =, integrator = }).
  j["physics"] = {{"integrator", info.integrator}, {"step_s", sim.getStepSize()}};
  j["sim_time_s"] = sim.getTime();
  j["wall_time_s"] = info.wall_time_s;
  j["real_time_factor"] = info.wall_time_s > 0 ? sim.getTime() / info.wall_time_s : 0.0;
  // Which Simbody the speed came from (tools/build_simbody.sh's Release build or the system's).
  j["simbody_build"] = CRAWLSIM_SIMBODY_BUILD;
  j["fell"] = m.fell();
  j["fall_time_s"] = m.fallTime() ? ordered_json(*m.fallTime()) : ordered_json(nullptr);
  if (m.fell()) j["fall_reason"] = m.fallReason();
  j["distance_m"] = m.distance();
  j["mean_speed_mps"] = sim.getTime() > 0 ? m.distance() / sim.getTime() : 0.0;
  j["heading_change_deg"] = m.headingChangeDeg();
  ordered_json duty;
  for (int l = 0; l < kNumLimbs; ++l) duty[std::string(kLimbNames[l])] = m.dutyFactor(l);
  j["duty_factor"] = duty;
  ordered_json tds = ordered_json::array();
  for (const auto& td : m.touchdowns()) tds.push_back({{"limb", td.limb}, {"t", td.t}, {"x", td.x}, {"y", td.y}});
  j["touchdowns"] = tds;
  // Every mark not reached says why (`reason`, a name scripts outside rely on).
  ordered_json marks = ordered_json::array();
  for (const auto& mk : sim.controller().decision().marks()) {
    auto opt = [](const std::optional<double>& v) { return v ? ordered_json(*v) : ordered_json(nullptr); };
    marks.push_back({{"id", mk.id},
                     {"x", mk.x},
                     {"y", mk.y},
                     {"reached", mk.reached},
                     {"hand", mk.used_hand ? ordered_json(std::string(handName(*mk.used_hand))) : ordered_json(nullptr)},
                     {"reach_start_s", opt(mk.reach_start_s)},
                     {"touchdown_s", opt(mk.touchdown_s)},
                     {"error_m", opt(mk.error_m)},
                     {"reached_s", opt(mk.reached_s)},
                     {"attempts", mk.attempts}, {"unsafe_skips", mk.unsafe_skips},
                     {"reason", mk.reached ? ordered_json(nullptr) : ordered_json(describeMiss(sim, mk))}});
  }
  j["marks"] = marks;
  ordered_json ex = ordered_json::array();
  for (const auto& e : info.expectations) {
    ordered_json item = {{"text", e.text}, {"passed", e.passed}};
    if (!e.detail.empty()) item["detail"] = e.detail;
    ex.push_back(item);
  }
  j["expectations"] = ex;
  j["exit_code"] = info.exit_code;
  j["error"] = info.error ? ordered_json(*info.error) : ordered_json(nullptr);
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << j.dump(2) << "\n";
}

}  // namespace crawlsim
