#include "app/ScenarioSession.h"

#include <filesystem>

#include "app/RunCommand.h"
#include "model/ModelLoader.h"

namespace fs = std::filesystem;

namespace crawlsim {

ScenarioSession::ScenarioSession(const std::string& file, std::uint64_t seed)
    : file_(file), lua_({}, seed), api_(lua_, params_) {
  if (!file_.empty()) lua_.setModuleDirectory((fs::path(scenarioDir(file_)) / "lib").string());
}

void ScenarioSession::load() {
  if (file_.empty()) return;
  if (!fs::exists(file_)) throw LuaError(file_ + ": no such scenario file");
  api_.load(file_);
}

Simulation& ScenarioSession::start() {
  // Without a scenario file, model names resolve as if from scenarios/.
  model_ = loadRobotModel(resolveModelPath(config().model, file_.empty() ? "scenarios/repl.lua" : file_));
  PhysicsOptions physics;
  physics.step = config().step;
  sim_ = std::make_unique<Simulation>(model_, &params_, physics);
  try {
    sim_->initialize();
  } catch (const ModelError&) {
    throw;
  } catch (const std::exception& e) {
    throw ModelError(e.what());
  }
  api_.attach(sim_.get());
  return *sim_;
}

}  // namespace crawlsim
