#include "sim/ScenarioPort.h"

#include <stdexcept>
#include <string>

#include "params/ParamRegistry.h"
#include "sim/Simulation.h"

namespace crawlsim {

void ScenarioPort::attach(Simulation* sim) {
  sim_ = sim;
  if (sim_)
    for (const auto& m : pending_) sim_->controller().decision().addMark(m);
}

double ScenarioPort::getTime() const { return sim_ ? sim_->getTime() : 0.0; }

double ScenarioPort::getStepSize() const { return running().getStepSize(); }

const Simulation& ScenarioPort::running() const {
  if (!sim_) throw std::logic_error("ScenarioPort: no run attached");
  return *sim_;
}

Simulation& ScenarioPort::running() {
  if (!sim_) throw std::logic_error("ScenarioPort: no run attached");
  return *sim_;
}

const std::vector<Mark>& ScenarioPort::getMarks() const {
  return sim_ ? sim_->controller().decision().marks() : pending_;
}

const Mark* ScenarioPort::findMark(const std::string& id) const {
  if (sim_) {
    const int i = sim_->controller().decision().findMark(id);
    return i < 0 ? nullptr : &sim_->controller().decision().marks()[static_cast<std::size_t>(i)];
  }
  pending_index_.sync(pending_);
  const int i = pending_index_.findId(id);
  return i < 0 ? nullptr : &pending_[static_cast<std::size_t>(i)];
}

void ScenarioPort::addMark(const Mark& m) {
  if (sim_) sim_->controller().decision().addMark(m);
  else pending_.push_back(m);
}

bool ScenarioPort::removeMark(const std::string& id) {
  if (sim_) return sim_->controller().decision().removeMark(id);
  for (auto it = pending_.begin(); it != pending_.end(); ++it)
    if (it->id == id) {
      pending_.erase(it);
      return true;
    }
  return false;
}

const RobotSensors& ScenarioPort::getSensors() const { return running().getSensors(); }

const OscillatorState& ScenarioPort::getOscillator(Limb l) const {
  return running().controller().getCpgState()[static_cast<std::size_t>(l)];
}

double ScenarioPort::calcPhase(Limb l) const { return running().controller().calcPhase(l); }

ScenarioPort::JointReading ScenarioPort::readJoint(int joint) const {
  if (joint < 0 || joint >= kNumJoints) throw std::out_of_range("ScenarioPort::readJoint: no joint " + std::to_string(joint));
  const Simulation& sim = running();
  JointReading r;
  r.target = sim.controller().getCommand().target[static_cast<std::size_t>(joint)];
  r.angle = sim.getSensors().q[static_cast<std::size_t>(joint)];
  r.rhythmic = sim.controller().calcRhythmicTarget(joint);
  r.discrete = sim.controller().getDiscrete(joint);
  return r;
}

const GaitMetrics& ScenarioPort::getMetrics() const { return running().metrics(); }

const DecisionRules& ScenarioPort::getRules() const { return running().controller().decision().getRules(); }

DecisionRules& ScenarioPort::updRules() { return running().controller().decision().updRules(); }

void ScenarioPort::declareRulesPure() { running().controller().decision().declareRulesPure(); }

double ScenarioPort::calcSwingProgress(const DecisionLayer::Context& ctx, Hand h) const {
  return running().controller().decision().calcSwingProgress(ctx, h);
}

std::optional<Touchdown> ScenarioPort::findNaturalLanding(const std::string& limb, double after_s) {
  if (!plain_crawl_) throw std::logic_error("no plain crawl to take natural landings from");
  const double until = after_s + kNaturalLandingWindow;
  // Every registered parameter equal: the same crawl.
  const bool same = sameParams(plain_params_, params_);
  if (!same || until > plain_until_) {
    plain_touchdowns_ = plain_crawl_(params_, until);
    plain_params_ = params_, plain_until_ = until;
  }
  for (const Touchdown& td : plain_touchdowns_)
    if (td.limb == limb && td.t > after_s && td.t <= until) return td;
  return std::nullopt;
}

}  // namespace crawlsim
