#include "app/ScenarioSession.h"

#include <filesystem>
#include <stdexcept>
#include <fmt/format.h>

#include "ModelLoader.h"
#include "app/RunCommand.h"

namespace fs = std::filesystem;

namespace crawlsim {

ScenarioSession::ScenarioSession(const std::string& file, std::uint64_t seed)
    : file_(file), lua_({}, seed), api_(lua_, params_) {
  if (!file_.empty()) lua_.setModuleDirectory((fs::path(scenarioDir(file_)) / "lib").string());
  // natural_landing(): a plain crawl of this scenario as configured so far (its model and
  // step; the command line's --step and --integrator apply from open() on).
  api_.port().setPlainCrawl([this](const ControllerParams& p, double until) {
    const RobotModel model = loadRobotModel(resolveModelPath(config().model, file_.empty() ? "scenarios/repl.lua" : file_));
    const PhysicsOptions physics = physicsOptions();
    ControllerParams params = p;
    Simulation plain(model, &params, physics);
    plain.initialize();
    while (plain.getTime() < until - 0.5 * physics.step) plain.step();
    return plain.metrics().touchdowns();
  });
}

PhysicsOptions ScenarioSession::physicsOptions() {
  PhysicsOptions physics;
  physics.step = config().step;
  // scenario{} checked the name against the same list (params/ScenarioOptions.cpp).
  if (!parseIntegrator(config().integrator, physics.integrator))
    throw std::logic_error("scenario integrator '" + config().integrator + "' unknown to the physics");
  return physics;
}

void ScenarioSession::load() {
  if (file_.empty()) return;
  if (!fs::exists(file_)) throw LuaError(file_ + ": no such scenario file");
  api_.load(file_);
}

void ScenarioSession::start() {
  // Without a scenario file, model names resolve as if from scenarios/.
  model_ = loadRobotModel(resolveModelPath(config().model, file_.empty() ? "scenarios/repl.lua" : file_));
  const PhysicsOptions physics = physicsOptions();
  sim_ = std::make_unique<Simulation>(model_, &params_, physics);
  try {
    sim_->initialize();
  } catch (const ModelError&) {
    throw;
  } catch (const std::exception& e) {
    throw ModelError(e.what());
  }
  api_.attach(sim_.get());
  runner_ = std::make_unique<Runner>(*sim_);
  runner_->addObserver(&api_);
  start_ = saveState();
}

int ScenarioSession::open(const OpenOptions& o, std::string& error) {
  if (o.seed) api_.setSeedOverride(*o.seed);
  try {
    load();
    if (file_.empty()) config().name = o.name_without_file;
    if (o.duration) config().duration = *o.duration;
    if (o.step) config().step = *o.step;
    if (o.integrator) config().integrator = getIntegratorName(*o.integrator);
    if (o.seed) config().seed = *o.seed;
    if (o.before_start) o.before_start(*this);
    // The relations between the options as overridden (--step against the script's log_dt).
    if (const std::string why = checkScenarioRelations(config()); !why.empty())
      throw LuaError((file_.empty() ? std::string("scenario") : file_) + ": " + why);
  } catch (const LuaError& e) {
    error = e.what();
    return kExitBadInput;
  }
  if (!o.start_simulation) return kExitOk;
  try {
    start();
  } catch (const ModelError& e) {
    error = std::string("model: ") + e.what();
    return kExitBadInput;
  }
  return kExitOk;
}

RunOutcome ScenarioSession::runToEnd() { return runGuarded(/*start=*/true); }

RunOutcome ScenarioSession::continueToEnd() { return runGuarded(/*start=*/false); }

RunOutcome ScenarioSession::runGuarded(bool start) {
  RunOutcome out;
  try {
    if (start) runner_->start();
    if (!runner_->runUntil(config().duration)) {
      out.exit_code = kExitInterrupted;
      out.error = fmt::format("interrupted at t={:.3f} s", sim_->getTime());
    }
  } catch (const LuaError& e) {
    out.exit_code = kExitBadInput;
    out.error = e.what();
  } catch (const SimulationDiverged& e) {
    out.exit_code = kExitSimFailed;
    out.error = e.what();
  }
  runner_->finish();
  return out;
}

SessionSnapshot ScenarioSession::saveState() const { return SessionSnapshot{sim_->saveState(), api_.getRunState()}; }

void ScenarioSession::restoreState(const SessionSnapshot& snapshot) {
  sim_->restoreState(snapshot.sim);
  api_.setRunState(snapshot.script);
}

void ScenarioSession::reset() {
  restoreState(*start_);
  runner_->start();
}

}  // namespace crawlsim
