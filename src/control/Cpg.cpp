#include "control/Cpg.h"

#include <cmath>
#include <cstring>
#include <type_traits>

namespace crawlsim {

double Cpg::calcK(const CpgState& s, Limb i) const {
  const auto& p = *p_;
  double yi = s[index(i)].y;
  double yj = s[index(contralateral(i))].y;
  return p.k_stance / ((std::exp(-p.b * yi) + 1.0) * (std::exp(-p.k * yj) + 1.0)) +
         p.k_swing / (std::exp(p.b * yi) + 1.0);
}

double Cpg::calcAlpha(const CpgState& s, Limb i) const {
  const auto& p = *p_;
  double xi = s[index(i)].x;
  return p.nu * (1.0 + p.beta * std::exp(-p.sigma * xi * xi));
}

CpgState Cpg::calcDerivative(const CpgState& s) const {
  const auto& p = *p_;
  CpgState d;
  for (int n = 0; n < kNumLimbs; ++n) {
    Limb i = limbAt(n);
    double x = s[n].x, y = s[n].y;
    double K = calcK(s, i);
    double a = calcAlpha(s, i);
    double yj = s[index(contralateral(i))].y;
    double yl = s[index(diagonal(i))].y;
    d[n].x = y;
    d[n].y = a * y * (K * (p.mu * p.mu - x * x) - y * y) - K * x - p.c1 * yj + p.c2 * yl;
  }
  return d;
}

void Cpg::step(CpgState& s, double h) const {
  auto axpy = [](const CpgState& a, const CpgState& d, double f) {
    CpgState r;
    for (int n = 0; n < kNumLimbs; ++n) r[n] = {a[n].x + f * d[n].x, a[n].y + f * d[n].y};
    return r;
  };
  CpgState k1 = calcDerivative(s);
  CpgState k2 = calcDerivative(axpy(s, k1, h / 2));
  CpgState k3 = calcDerivative(axpy(s, k2, h / 2));
  CpgState k4 = calcDerivative(axpy(s, k3, h));
  for (int n = 0; n < kNumLimbs; ++n) {
    s[n].x += h / 6 * (k1[n].x + 2 * k2[n].x + 2 * k3[n].x + k4[n].x);
    s[n].y += h / 6 * (k1[n].y + 2 * k2[n].y + 2 * k3[n].y + k4[n].y);
  }
}

double Cpg::calcPhase(const CpgState& s, Limb i) const {
  // Scale y by the current angular rate so the orbit is close to a circle in both halves.
  const auto& o = s[index(i)];
  double w = std::sqrt(std::max(calcK(s, i), 1e-9));
  double theta = std::atan2(o.y / w, -o.x);  // 0 at x = -mu, y = 0 (stance onset)
  double phase = theta / (2 * M_PI);
  if (phase < 0) phase += 1.0;
  // atan2 puts stance (y > 0) in [0, 0.5) and swing in [0.5, 1).
  // phase == 1.0 only by rounding (y < 0 tiny, end of swing): stay in swing.
  return phase >= 1.0 ? std::nextafter(1.0, 0.0) : phase;
}

Cpg::StanceOnset Cpg::predictStanceOnset(const CpgState& s0, Limb i, double h, double horizon) const {
  long n = 0;
  double f = 0;
  return predictStanceOnset(s0, i, h, horizon, nullptr, n, f);
}

Cpg::StanceOnset Cpg::predictStanceOnset(const CpgState& s0, Limb i, double h, double horizon,
                                         std::vector<CpgState>* path, long& n, double& f) const {
  StanceOnset r;
  CpgState s = s0;
  double prevY = s[index(i)].y;
  double prevX = s[index(i)].x;
  if (path) path->clear();
  for (n = 0; static_cast<double>(n) * h < horizon; ++n) {
    step(s, h);
    double y = s[index(i)].y;
    if (prevY <= 0 && y > 0) {
      // Linear interpolation of the crossing inside the last step.
      f = prevY / (prevY - y);
      r.x = prevX + f * (s[index(i)].x - prevX);
      r.time = (static_cast<double>(n) + f) * h;
      r.found = true;
      return r;
    }
    if (path) path->push_back(s);
    prevY = y;
    prevX = s[index(i)].x;
  }
  return r;
}

namespace {
// Bitwise equality: a kept state must be exactly the state it stands for.
template <class T>
bool sameBits(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
}  // namespace

Cpg::StanceOnset StanceOnsetPredictor::predict(const Cpg& cpg, const CpgState& s, Limb i, double h, double horizon) {
  Entry& e = cache_[index(i)];
  if (e.valid && e.h == h && e.horizon == horizon && sameBits(e.params, cpg.params())) {
    // s = the kept copy's state after j + 1 steps: the copy from it takes the kept steps
    // j + 2 .. n (no crossing, as in the kept copy) and then the crossing's step, so it
    // finds the same crossing after n - j - 1 steps (and n h < horizon bounds those).
    for (std::size_t j = e.cursor; j < e.path.size(); ++j)
      if (sameBits(e.path[j], s)) {
        ++hits_;
        e.cursor = j;
        Cpg::StanceOnset r;
        r.x = e.x;
        r.time = (static_cast<double>(e.n - static_cast<long>(j) - 1) + e.f) * h;
        r.found = true;
        return r;
      }
  }
  ++misses_;
  const Cpg::StanceOnset r = cpg.predictStanceOnset(s, i, h, horizon, &e.path, e.n, e.f);
  e.valid = r.found;
  e.params = cpg.params();
  e.h = h;
  e.horizon = horizon;
  e.cursor = 0;
  e.x = r.x;
  return r;
}

CpgState Cpg::trotStart(const CpgParams& p, double scale) {
  // On the trot orbit at x = 0, so every flexion target starts at its posture: the
  // diagonal pair (left arm, right leg) in mid-stance, the other pair in mid-swing.
  CpgState s;
  const double yStance = scale * p.mu * std::sqrt(p.k_stance), ySwing = -scale * p.mu * std::sqrt(p.k_swing);
  s[index(Limb::LeftArm)] = {0.0, yStance};
  s[index(Limb::RightLeg)] = {0.0, yStance};
  s[index(Limb::RightArm)] = {0.0, ySwing};
  s[index(Limb::LeftLeg)] = {0.0, ySwing};
  return s;
}

}  // namespace crawlsim
