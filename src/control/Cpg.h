#pragma once
// The rhythmic primitive: four coupled oscillators, exactly eqs. 1-4 of the paper.
#include <array>
#include <cstddef>
#include <vector>

#include "model/Limb.h"
#include "control/Parameters.h"

namespace crawlsim {

struct OscillatorState {
  double x = 0, y = 0;
};

using CpgState = std::array<OscillatorState, kNumLimbs>;

class Cpg {
 public:
  explicit Cpg(const CpgParams* params) : p_(params) {}

  // dx/dt, dy/dt of all four oscillators (eqs. 1-2).
  CpgState calcDerivative(const CpgState& s) const;
  // K_i (eq. 3) and alpha_i (eq. 4).
  double calcK(const CpgState& s, Limb i) const;
  double calcAlpha(const CpgState& s, Limb i) const;

  // One classical Runge-Kutta step of length h (the parameters are held over the step).
  void step(CpgState& s, double h) const;

  // Geometric phase in [0, 1): 0 = stance onset (y crosses 0 upward), 0.5 = swing onset.
  double calcPhase(const CpgState& s, Limb i) const;
  static bool inStance(const OscillatorState& o) { return o.y > 0; }
  // Sensory feedback (decision.swing_on_unload): an oscillator in its stance's second half
  // (y > 0, x > 0) is moved to its swing onset, y just below 0 and x kept, from where eqs.
  // 1-2 carry it on (inside the limit cycle, which it rejoins). False, untouched, elsewhere.
  static bool startSwing(OscillatorState& o) {
    if (!(o.y > 0 && o.x > 0)) return false;
    o.y = -1e-9;
    return true;
  }

  // Integrates a copy forward until limb i next starts stance; returns x at that moment
  // (the rhythmic value the discrete goal is corrected by) and the time until it.
  struct StanceOnset {
    double x = 0, time = 0;
    bool found = false;
  };
  // The copy takes RK4 steps of h while n h < horizon (n steps taken); time = (n + f) h
  // with f the crossing's fraction of its step.
  StanceOnset predictStanceOnset(const CpgState& s, Limb i, double h, double horizon) const;

  // The default start: on the trot orbit at x = 0 (targets at posture), left arm and
  // right leg in mid-stance, the others in mid-swing.
  // `scale` < 1 starts inside the limit cycle: the gait then grows in smoothly.
  static CpgState trotStart(const CpgParams& p, double scale = 1.0);

  const CpgParams& params() const { return *p_; }

 private:
  friend class StanceOnsetPredictor;
  // predictStanceOnset from s; `path` (if not null) gets the copy's states after each step
  // up to the crossing's step, exclusive, and `n` the number of them.
  StanceOnset predictStanceOnset(const CpgState& s, Limb i, double h, double horizon, std::vector<CpgState>* path,
                                 long& n, double& f) const;
  const CpgParams* p_;
};

// predictStanceOnset for a CPG advanced by step(s, h): its result, bit for bit, without
// integrating again while the CPG follows the last prediction's copy. That copy's states
// are kept; when the state given is one of them, bitwise (same h, horizon and parameters:
// the CPG took the same RK4 steps), the copy from it is the rest of the kept one: the same
// crossing, the steps already taken fewer. Otherwise (parameters written, the crossing
// passed) it integrates anew. Cost of a kept answer: a few comparisons, no RK4 step.
class StanceOnsetPredictor {
 public:
  Cpg::StanceOnset predict(const Cpg& cpg, const CpgState& s, Limb i, double h, double horizon);
  // Calls answered from the kept copy / by a new integration (for tests and benchmarks).
  long getHits() const { return hits_; }
  long getMisses() const { return misses_; }

 private:
  struct Entry {
    bool valid = false;
    CpgParams params;
    double h = 0, horizon = 0;
    std::vector<CpgState> path;  // the copy's states after 1 .. n steps
    long n = 0;                  // steps before the crossing's step, from the copy's start
    std::size_t cursor = 0;      // where the last match was (calls come in time order)
    double f = 0, x = 0;
  };
  std::array<Entry, kNumLimbs> cache_{};
  long hits_ = 0, misses_ = 0;
};

}  // namespace crawlsim
