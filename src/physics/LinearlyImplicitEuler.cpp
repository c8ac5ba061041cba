#include "physics/LinearlyImplicitEuler.h"

#include <cmath>
#include <stdexcept>
#include <string>

using namespace SimTK;

namespace crawlsim {

void ForceJacobians::resize(int n, bool with_stiffness) {
  n_ = n;
  with_stiffness_ = with_stiffness;
  damping_.assign(static_cast<std::size_t>(n) * n, 0.0);
  stiffness_.assign(with_stiffness ? static_cast<std::size_t>(n) * n : 0, 0.0);
}

void ForceJacobians::clear() {
  std::fill(damping_.begin(), damping_.end(), 0.0);
  std::fill(stiffness_.begin(), stiffness_.end(), 0.0);
}

void ForceJacobians::addMobility(int u, double c, double k) {
  const std::size_t ii = static_cast<std::size_t>(u) * n_ + u;
  damping_[ii] += c;
  if (with_stiffness_) stiffness_[ii] += k;
}

void ForceJacobians::addAlong(const std::vector<double>& J, double c, double k) {
  int nz[64], m = 0;  // a row touches one limb's and the torso's mobilities only
  for (int i = 0; i < n_ && m < 64; ++i)
    if (J[i] != 0) nz[m++] = i;
  if (m == 64) throw std::runtime_error("ForceJacobians::addAlong: more than 64 mobilities in a row");
  for (int a = 0; a < m; ++a) {
    const int i = nz[a];
    double* d = &damping_[static_cast<std::size_t>(i) * n_];
    const double ci = c * J[i];
    for (int b = 0; b < m; ++b) d[nz[b]] += ci * J[nz[b]];
    if (!with_stiffness_) continue;
    double* s = &stiffness_[static_cast<std::size_t>(i) * n_];
    const double ki = k * J[i];
    for (int b = 0; b < m; ++b) s[nz[b]] += ki * J[nz[b]];
  }
}

void ForceJacobians::calcPointJacobianRow(MobilizedBodyIndex b, const Vec3& X, const Vec3& d,
                                          std::vector<double>& row) const {
  row.assign(n_, 0.0);
  for (int u : chain_[b]) row[u] = dot(d, v0_[u] + w_[u] % X);
}

void ForceJacobians::calcAngularJacobianRow(MobilizedBodyIndex b, const Vec3& d, std::vector<double>& row) const {
  row.assign(n_, 0.0);
  for (int u : chain_[b]) row[u] = dot(d, w_[u]);
}

void LinearlyImplicitEuler::initTopology(const State& s) {
  const SimbodyMatterSubsystem& matter = system_.getMatterSubsystem();
  const int n = s.getNU();
  jac_.resize(n, implicit_stiffness_);
  jac_.chain_.assign(matter.getNumBodies(), {});
  jac_.w_.assign(n, Vec3(0));
  jac_.v0_.assign(n, Vec3(0));
  quaternion_q_.clear();
  for (MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
    const MobilizedBody& mb = matter.getMobilizedBody(b);
    for (MobilizedBodyIndex a = b; a != 0; a = matter.getMobilizedBody(a).getParentMobilizedBody().getMobilizedBodyIndex()) {
      const MobilizedBody& ma = matter.getMobilizedBody(a);
      for (int k = 0; k < ma.getNumU(s); ++k) jac_.chain_[b].push_back(ma.getFirstUIndex(s) + k);
    }
    // Simbody puts a quaternion first, with one q more than u (Free, Ball).
    if (mb.getNumQ(s) == mb.getNumU(s) + 1) quaternion_q_.push_back(mb.getFirstQIndex(s));
  }
  A_.resize(static_cast<std::size_t>(n) * n);
  b_.resize(n);
  zero_udot_.resize(n);
  zero_udot_ = 0;
  mobility_.resize(n);
  body_.resize(matter.getNumBodies());
}

void LinearlyImplicitEuler::calcMotions(const State& s) {
  const SimbodyMatterSubsystem& matter = system_.getMatterSubsystem();
  for (MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
    const MobilizedBody& mb = matter.getMobilizedBody(b);
    const Vec3& p = mb.getBodyOriginLocation(s);
    for (int k = 0; k < mb.getNumU(s); ++k) {
      const SpatialVec H = mb.getHCol(s, MobilizerUIndex(k));  // (w, v of B's origin) for u_k = 1
      const int u = mb.getFirstUIndex(s) + k;
      jac_.w_[u] = H[0];
      jac_.v0_[u] = H[1] - H[0] % p;
    }
  }
}

void LinearlyImplicitEuler::calcMassMatrix(const State& s) {
  // Kinetic energy of body c: m |v_com|^2 / 2 + w^T I_com w / 2, each linear in the u of its
  // chain: M_ij = sum_c m vcom_i . vcom_j + w_i^T I_com w_j.
  const SimbodyMatterSubsystem& matter = system_.getMatterSubsystem();
  const int n = jac_.n_;
  std::fill(A_.begin(), A_.end(), 0.0);
  Vec3 vc[32], Iw[32];
  for (MobilizedBodyIndex c(1); c < matter.getNumBodies(); ++c) {
    const MobilizedBody& mb = matter.getMobilizedBody(c);
    const MassProperties& mp = mb.getBodyMassProperties(s);
    const Transform& X = mb.getBodyTransform(s);
    const double m = mp.getMass();
    const Vec3 com = X * mp.getMassCenter();
    const Mat33 R = X.R().asMat33();
    const Mat33 I = R * mp.calcCentralInertia().toMat33() * ~R;  // about the mass centre, in Ground
    const std::vector<int>& ch = jac_.chain_[c];
    const int nc = static_cast<int>(ch.size());
    if (nc > 32) throw std::runtime_error("LinearlyImplicitEuler: a body with more than 32 mobilities to Ground");
    for (int a = 0; a < nc; ++a) {
      vc[a] = jac_.v0_[ch[a]] + jac_.w_[ch[a]] % com;
      Iw[a] = I * jac_.w_[ch[a]];
    }
    for (int a = 0; a < nc; ++a) {  // each unordered pair once
      double* row = &A_[static_cast<std::size_t>(ch[a]) * n];
      const Vec3 mv = m * vc[a], w = jac_.w_[ch[a]];
      for (int b = 0; b <= a; ++b) row[ch[b]] += dot(mv, vc[b]) + dot(w, Iw[b]);
    }
  }
  // Each pair (i, j), i != j, went to one of M_ij, M_ji: their sum is the entry.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j) {
      double& lo = A_[static_cast<std::size_t>(i) * n + j];
      double& up = A_[static_cast<std::size_t>(j) * n + i];
      lo = up = lo + up;
    }
}

std::vector<double> LinearlyImplicitEuler::calcMassMatrixForTest(const State& s) {
  system_.realize(s, Stage::Position);
  if (jac_.size() != s.getNU()) initTopology(s);
  calcMotions(s);
  calcMassMatrix(s);
  return A_;
}

LinearlyImplicitEuler::LinearlyImplicitEuler(const MultibodySystem& system, ForceModel forces, double h,
                                             bool implicit_stiffness)
    : system_(system), forces_(std::move(forces)), h_(h), implicit_stiffness_(implicit_stiffness) {
  if (!(h > 0)) throw std::invalid_argument("LinearlyImplicitEuler: step must be > 0");
}

namespace {
// In-place Cholesky solve of the SPD n x n row-major A x = b (b becomes x). False if A is
// not positive definite.
bool solveCholesky(std::vector<double>& A, std::vector<double>& b, int n) {
  for (int j = 0; j < n; ++j) {
    double* Aj = &A[static_cast<std::size_t>(j) * n];
    double d = Aj[j];
    for (int k = 0; k < j; ++k) d -= Aj[k] * Aj[k];
    if (!(d > 0)) return false;
    d = std::sqrt(d);
    Aj[j] = d;
    for (int i = j + 1; i < n; ++i) {
      double* Ai = &A[static_cast<std::size_t>(i) * n];
      double v = Ai[j];
      for (int k = 0; k < j; ++k) v -= Ai[k] * Aj[k];
      Ai[j] = v / d;
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = b
    const double* Ai = &A[static_cast<std::size_t>(i) * n];
    double v = b[i];
    for (int k = 0; k < i; ++k) v -= Ai[k] * b[k];
    b[i] = v / Ai[i];
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y
    double v = b[i];
    for (int k = i + 1; k < n; ++k) v -= A[static_cast<std::size_t>(k) * n + i] * b[k];
    b[i] = v / A[static_cast<std::size_t>(i) * n + i];
  }
  return true;
}
}  // namespace

void LinearlyImplicitEuler::step(State& s) { step(s, s.getTime() + h_); }

void LinearlyImplicitEuler::step(State& s, double t_end) {
  const SimbodyMatterSubsystem& matter = system_.getMatterSubsystem();
  system_.realize(s, Stage::Velocity);
  const int n = s.getNU();
  if (jac_.size() != n) initTopology(s);
  calcMotions(s);
  mobility_ = 0;
  body_ = SpatialVec(Vec3(0), Vec3(0));
  jac_.clear();
  forces_(s, mobility_, body_, jac_);

  // residual = M 0 + c - f: the generalised force that the velocity change answers.
  matter.calcResidualForceIgnoringConstraints(s, mobility_, body_, zero_udot_, residual_);
  calcMassMatrix(s);  // into A_

  const double h = h_, h2 = h * h;
  const std::vector<double>& D = jac_.getDamping();
  const std::vector<double>& K = jac_.getStiffness();
  // u and the residual as plain arrays: Simbody's Vector element access is a call each.
  const Vector& uVec = s.getU();
  u_.resize(n);
  for (int j = 0; j < n; ++j) u_[j] = uVec[j];
  const double* u = u_.data();
  for (int i = 0; i < n; ++i) {
    double bi = -h * residual_[i];
    double* Ai = &A_[static_cast<std::size_t>(i) * n];
    const double* Di = &D[static_cast<std::size_t>(i) * n];
    if (implicit_stiffness_) {
      const double* Ki = &K[static_cast<std::size_t>(i) * n];
      for (int j = 0; j < n; ++j) {
        Ai[j] = Ai[j] + h * Di[j] + h2 * Ki[j];
        bi -= h2 * Ki[j] * u[j];
      }
    } else {
      for (int j = 0; j < n; ++j) Ai[j] = Ai[j] + h * Di[j];
    }
    b_[i] = bi;
  }
  if (!solveCholesky(A_, b_, n))
    throw std::runtime_error("LinearlyImplicitEuler: M + h D + h^2 K is not positive definite at t=" +
                             std::to_string(s.getTime()) + " s");

  Vector& uNew = s.updU();
  for (int i = 0; i < n; ++i) uNew[i] += b_[i];
  // q+ = q + h N(q) u+ (Position stays realized: only u changed so far).
  matter.multiplyByN(s, false, s.getU(), qdot_);
  Vector& q = s.updQ();
  for (int i = 0; i < s.getNQ(); ++i) q[i] += h * qdot_[i];
  for (int q0 : quaternion_q_) {
    const double norm = std::sqrt(q[q0] * q[q0] + q[q0 + 1] * q[q0 + 1] + q[q0 + 2] * q[q0 + 2] + q[q0 + 3] * q[q0 + 3]);
    for (int k = 0; k < 4; ++k) q[q0 + k] /= norm;
  }
  s.setTime(t_end);
  system_.realize(s, Stage::Velocity);
}

void addGravity(const SimbodyMatterSubsystem& matter, const State& s, const Vec3& g, Vector_<SpatialVec>& body) {
  for (MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
    const MobilizedBody& mb = matter.getMobilizedBody(b);
    const MassProperties& mp = mb.getBodyMassProperties(s);
    mb.applyForceToBodyPoint(s, mp.getMassCenter(), mp.getMass() * g, body);
  }
}

}  // namespace crawlsim
