#pragma once
// The rhythmic primitive: four coupled oscillators, exactly eqs. 1-4 of the paper.
#include <array>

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

  // Integrates a copy forward until limb i next starts stance; returns x at that moment
  // (the rhythmic value the discrete goal is corrected by) and the time until it.
  struct StanceOnset {
    double x = 0, time = 0;
    bool found = false;
  };
  StanceOnset predictStanceOnset(const CpgState& s, Limb i, double h, double horizon) const;

  // The default start: on the trot orbit at x = 0 (targets at posture), left arm and
  // right leg in mid-stance, the others in mid-swing.
  // `scale` < 1 starts inside the limit cycle: the gait then grows in smoothly.
  static CpgState trotStart(const CpgParams& p, double scale = 1.0);

  const CpgParams& params() const { return *p_; }

 private:
  const CpgParams* p_;
};

}  // namespace crawlsim
