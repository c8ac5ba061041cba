#pragma once
// Gait adaptation before a mark (the paper's future work, issue 12): over the steps before
// each pending mark, the planner lowers the oscillators' amplitude mu so the strides
// shorten and the chosen hand's natural landing comes onto the mark; the discrete
// primitive does the last correction. mu is the only lever: the stride saturates at
// ~0.285 m above mu = 0.3 (measured on the crawl), so a landing is moved forward by choosing a
// later step and shortening the ones before, and it shrinks about in proportion with mu
// (0.195 m at 0.2). One factor on mu sets the strides of both hands, and a course's marks
// alternate hands, so the marks of both are planned together (plan()). The change goes
// through the CPG's parameter (eqs. 1-4 smooth it), slowly: switched every half cycle at
// 1/s the factor made the gait stumble (strides of a plain crawl with a random factor in
// [0.75, 1] re-drawn at each landing scattered by 5.7 cm rms about a fit on the factors; at
// 0.25/s 1.5 cm; held for two cycles 0.5 cm). Idle (factor exactly 1) without marks.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "control/DecisionLayer.h"

namespace crawlsim {

class StepPlanner {
 public:
  explicit StepPlanner(const PlannerParams* p) : p_(p) {}

  void reset() {
    scale_ = 1.0;
    plan_ = Plan{};
    last_td_ = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
    last_td_valid_ = {};
    last_reach_ = {};
    stride_ = {kBaseStride, kBaseStride};
    onsets_ = {};
    scale_sum_ = {};
    scale_time_ = {};
    want_ = 1.0;
    forecast_ = Forecast{};
    next_plan_t_ = -1;
  }

  // Factor on cpg.mu for the next step (exactly 1 while idle).
  double getMuScale() const { return scale_; }
  struct Plan {
    int mark = -1;       // index in the decision layer's marks, -1 idle
    Hand hand = Hand::Left;
    int steps = 0;       // strides of that hand left before the landing that takes the mark
    double target_scale = 1.0;
  };
  const Plan& getPlan() const { return plan_; }

  // The forecast (planner.forecast): the plan's model puts each landing at the hand's last
  // one plus the travel its factors give, and after a reach that was off by 6 cm (robust sd,
  // 1 s ahead). The run's own copy, branched at the plan and crawled on with the plan's
  // factors (Simulation::step), says where the next landings come; the plan is made again at
  // the next step with each landing moved by what the copy showed.
  struct ForecastLandings {
    std::array<std::vector<Eigen::Vector2d>, 2> points;  // each hand's next landings, in order
  };
  // A plan was made at this step and asks for its forecast.
  bool wantsForecast() const { return forecast_.wanted; }
  void dropForecast() { forecast_.wanted = false; }
  // In the branch: crawl on with the plan's factors, one per half cycle, making no plan, and
  // record the landings.
  void beginForecast() {
    forecast_.wanted = false;
    forecast_.forced = true;
    forecast_.next = 1;
    forecast_.landings = ForecastLandings{};
  }
  // The branch has seen enough landings of both hands.
  bool isForecastDone() const {
    return forecast_.landings.points[0].size() >= kForecastLandings && forecast_.landings.points[1].size() >= kForecastLandings;
  }
  const ForecastLandings& getForecastLandings() const { return forecast_.landings; }
  // The landings of the last forecast given back (for tests and logs).
  const ForecastLandings& getLastForecast() const { return forecast_.given; }
  // A reach's first touchdown in the branch (the mark's index in the decision layer's marks).
  struct ForecastTouchdown {
    std::size_t mark = 0;
    Eigen::Vector2d point = Eigen::Vector2d::Zero();
  };
  // The forecast's aim correction (planner.aim_gain): a reach's own error. The copy runs the
  // reach too, so it shows where the hand will touch down; each mark whose reach touched
  // down in the branch and has not begun in the run gets aim_gain of that error along the
  // heading added to its aim (Mark::aim_dx/dy, at most kMaxAimCorrection), and the next
  // forecast shows the corrected reach. Along the heading only: across it the copies'
  // touchdowns lay inward, and a hand aimed further outward slid (Parameters.h).
  void correctReachAims(std::vector<Mark>& marks, const std::vector<ForecastTouchdown>& seen) const {
    if (p_->aim_gain <= 0) return;
    const Eigen::Vector2d& fwd = forecast_.fwd;
    for (const auto& td : seen) {
      Mark& m = marks[td.mark];
      if (m.reach_start_s) continue;
      Eigen::Vector2d c(m.aim_dx, m.aim_dy);
      c += p_->aim_gain * fwd.dot(Eigen::Vector2d(m.x, m.y) - td.point) * fwd;
      if (c.norm() > kMaxAimCorrection) c *= kMaxAimCorrection / c.norm();
      m.aim_dx = c.x(), m.aim_dy = c.y();
    }
  }

  // Back in the run: the landings the branch saw; the next step plans again with them.
  void setForecast(const ForecastLandings& f) {
    forecast_.wanted = false;  // the run was put back as it was when the plan asked
    forecast_.given = f;
    for (int hi = 0; hi < 2; ++hi) {
      auto& c = forecast_.correction[hi];
      c.clear();
      const auto& pts = f.points[hi];
      const auto& model = forecast_.modelled[hi];
      for (std::size_t n = 0; n < std::min(pts.size(), model.size()); ++n) c.push_back(forecast_.fwd.dot(pts[n]) - model[n]);
    }
    forecast_.replan = true;
  }

  void update(const DecisionLayer::Context& ctx, DecisionLayer& d, double dt) {
    const auto& s = *ctx.sensors;
    // Measured stride of each hand at the base amplitude (consecutive touchdowns).
    bool onsetNow = false;
    for (int hi = 0; hi < 2; ++hi) {
      // A step's touchdown (HandContactEdges: its first landing, not a scuff or a re-touch).
      // Its contact point is where this step landed (the hand's position at the oscillator's
      // stance onset lay up to ~0.1 m behind).
      if (!(ctx.edges && ctx.edges->touchdown[hi])) continue;
      onsetNow = true;
      landed_now_ = hi;
      ++onsets_[hi];
      // A landing that carries a reach lies where the arm put it, up to reach_distance off
      // the rhythm's; the next strides start from where the rhythm alone would have put the
      // hand (the decision layer's natural-landing prediction, calibrated). Taken from the
      // reach's contact point, the plans after each reach were off by the reach's correction.
      const Hand h = static_cast<Hand>(hi);
      const bool reach = d.getTask(h).phase != DecisionLayer::TaskPhase::Idle;
      const Eigen::Vector2d p = reach ? d.calcCalibratedLanding(ctx, h) : Eigen::Vector2d(s.contact[hi].point.head<2>());
      // The stride at the base amplitude: each settled stride over the mean factor on mu
      // since the last landing (the stride is about proportional to mu: 0.195 m at 0.2,
      // 0.285 m at 0.3). Measured only while the factor stayed 1, the first strides from
      // rest (~0.17 m) were kept for the whole run and every plan asked for twice the steps.
      // Strides are measured between natural landings only.
      if (last_td_valid_[hi] && !reach && !last_reach_[hi] && onsets_[hi] > kSettledOnsets && scale_time_[hi] > 0) {
        const double st = (p - last_td_[hi]).norm() / (scale_sum_[hi] / scale_time_[hi]);
        if (st > 0.1 && st < 0.4) stride_[hi] = st;
      }
      last_td_[hi] = p, last_td_valid_[hi] = true, last_reach_[hi] = reach;
      scale_sum_[hi] = scale_time_[hi] = 0;
      if (forecast_.forced) forecast_.landings.points[hi].push_back(p);
    }
    // Re-planned at each step's touchdown (a step-to-step decision, like footstep planners):
    // without the forecast, predictions made mid-stance a whole stride ahead scattered by
    // +-5 cm and a plan re-solved every control step flipped between landings.
    if (forecast_.forced) {
      // The branch: the plan's factor for each half cycle in turn, the last one held.
      if (onsetNow && forecast_.next < forecast_.schedule.size()) want_ = forecast_.schedule[forecast_.next++];
    } else if (p_->enabled) {
      // With the forecast the plan is also made between touchdowns, every replan_period.
      const bool due = p_->forecast && p_->replan_period > 0 && next_plan_t_ >= 0 && ctx.t >= next_plan_t_;
      if (onsetNow || due) {
        next_plan_t_ = ctx.t + p_->replan_period;
        forecast_.correction = {};
        forecast_.replan = false;
        want_ = plan(ctx, d);
        forecast_.wanted = p_->forecast && plan_.mark >= 0;
      } else if (forecast_.replan) {
        forecast_.replan = false;
        want_ = plan(ctx, d);
      }
    } else {
      want_ = 1.0;
    }
    const double want = want_;
    // Smooth: the amplitude changes at most max_rate per second.
    const double maxStep = p_->max_rate * dt;
    scale_ += std::clamp(want - scale_, -maxStep, maxStep);
    if (std::abs(scale_ - 1.0) < 1e-12 && want == 1.0) scale_ = 1.0;
    for (int hi = 0; hi < 2; ++hi) scale_sum_[hi] += scale_ * dt, scale_time_[hi] += dt;
  }

 private:
  static constexpr double kBaseStride = 0.285;  // m at mu = 0.3 (measured on the crawl)
  // m: the largest aim correction (a reach's forward range beyond its landing is 1-3 cm).
  static constexpr double kMaxAimCorrection = 0.04;
  // m: a mark up to this far behind the torso may still be ahead of a hand.
  static constexpr double kBehindTorso = 0.3;
  // m: a mark farther than this to the side of the torso's axis is beside the path, no
  // hand's to plan for (the hands land ~0.15 m to each side and reach ~0.05 m more).
  static constexpr double kAcrossTorso = 0.4;
  // Stance onsets of a hand before its strides are planned on: the crawl's first two
  // strides (0.17 m, then -0.04 m) are the start from rest, not its stride.
  static constexpr int kSettledOnsets = 3;

  // At each step's touchdown, the factor for the next half cycle. The body's travel over
  // half cycle j is (S/2) c_j, c_j one of the factors kLevelStep apart in [min_scale, 1],
  // moving at most one level from one half cycle to the next; a hand's landing lies its
  // last landing plus the travel since. Each mark (for its named hand, or the one on its
  // side) is taken by the first landing of its hand that comes within forward_reach of it,
  // at a cost 0 when that landing lies 0..2 aim_behind beyond the mark (the reach corrects
  // backward more easily than forward), the square of the distance to that core inside
  // [-forward_reach, back_reach], and 1 (a miss) plus 10 per m outside it. A small cost on
  // each half cycle slowed keeps the rhythm where no mark needs it. Solved by dynamic
  // programming over the next kEvents landings (state: the travel on a 1 mm grid and the
  // factor's level); the first half cycle's factor is applied and the rest re-planned at
  // the next touchdown. Planned one mark at a time (the nearest first, each with the factor
  // that suited it alone), the factor flipped between two hands' marks at every touchdown.
  double plan(const DecisionLayer::Context& ctx, DecisionLayer& d) {
    const auto& s = *ctx.sensors;
    auto& marks = d.marks();
    const Eigen::Vector2d fwd = calcTorsoForward(s);
    plan_ = Plan{};
    const int A = landed_now_, B = 1 - A;  // A landed now (event 0); B half a cycle ago, lands at event 1
    if (onsets_[0] < kSettledOnsets || onsets_[1] < kSettledOnsets) return 1.0;
    const double S = stride();
    std::array<double, kMaxLevels> level{}, inc{};
    const int levels = std::clamp(static_cast<int>(std::lround((1.0 - p_->min_scale) / kLevelStep)) + 1, 2, kMaxLevels);
    for (int l = 0; l < levels; ++l) {
      level[l] = p_->min_scale + (1.0 - p_->min_scale) * l / (levels - 1);
      inc[l] = 0.5 * S * level[l];
    }
    const double c0 = scale_time_[B] > 0 ? scale_sum_[B] / scale_time_[B] : scale_;
    // Along the heading: each hand's last landing, and the base its landings add travel to.
    std::array<double, 2> X{fwd.dot(last_td_[0]), fwd.dot(last_td_[1])}, base{};
    base[A] = X[A];
    base[B] = X[B] + 0.5 * S * c0;
    const int landingsB = (kEvents + 1) / 2, landingsA = kEvents / 2;
    jm_.clear();
    near_.clear();
    d.findMarksNear(s.torso_position.x(), s.torso_position.y(), std::max(p_->horizon, kBehindTorso), near_);
    for (const int i : near_) {
      Mark& m = marks[static_cast<std::size_t>(i)];
      m.planned_landing = 0;
      if (!m.active || m.reached || m.passed || m.reach_start_s) continue;
      if (d.getTask(Hand::Left).mark == i || d.getTask(Hand::Right).mark == i) continue;
      const Eigen::Vector2d rel = Eigen::Vector2d(m.x, m.y) - s.torso_position.head<2>();
      const double ahead = fwd.dot(rel);
      if (ahead < -kBehindTorso || ahead > p_->horizon) continue;
      if (std::abs(fwd.x() * rel.y() - fwd.y() * rel.x()) > kAcrossTorso) continue;
      const Hand h = m.hand ? *m.hand : calcSideOf(s, m.x, m.y);
      m.planned_hand = h;
      const int hi = static_cast<int>(h);
      const double D = fwd.dot(Eigen::Vector2d(m.x, m.y));
      const double lo = D - p_->forward_reach;
      if (lo <= X[hi]) continue;  // the hand's landing now (or behind it): the reach's
      // Only marks the hand surely passes within the horizon (a path that merely put a mark
      // beyond it would escape its cost).
      const int n = hi == B ? landingsB : landingsA;
      if (lo > X[hi] + n * 2 * inc[0] + (hi == B ? 0.5 * S * (c0 - level[0]) : 0.0)) continue;
      jm_.push_back({D, hi, i});
    }
    if (jm_.empty()) return 1.0;
    std::sort(jm_.begin(), jm_.end(), [](const JointMark& a, const JointMark& b) { return a.D < b.D; });
    auto penalty = [this](double u) {
      const double core = 2 * p_->aim_behind;
      const double out = u < 0 ? -u : (u > core ? u - core : 0.0);
      double c = kInsideWeight * out * out;
      if (u < -p_->forward_reach) c += 1.0 + kOutsideWeight * (-p_->forward_reach - u);
      if (u > p_->back_reach) c += 1.0 + kOutsideWeight * (u - p_->back_reach);
      return c;
    };
    // Layers of nodes; node index = travel bin * levels + level.
    const double q = kGrid;
    const double incMin = inc[0], incMax = inc[levels - 1];
    layers_.resize(kEvents + 1);
    int level0 = 0;  // the level nearest the factor now
    for (int l = 1; l < levels; ++l)
      if (std::abs(level[l] - scale_) < std::abs(level[level0] - scale_)) level0 = l;
    layers_[0].assign(1, Node{0.0, -0.5 * S * c0, 0.0, -1, true, level0});
    std::array<int, kEvents + 1> bin0{}, width{};
    bin0[0] = 0, width[0] = 1;
    for (int e = 1; e <= kEvents; ++e) {
      bin0[e] = static_cast<int>(std::floor(e * incMin / q)) - 1;
      width[e] = static_cast<int>(std::ceil(e * incMax / q)) + 2 - bin0[e];
      auto& layer = layers_[e];
      layer.assign(static_cast<std::size_t>(width[e] * levels), Node{});
      const int hi = (e % 2 == 1) ? B : A;
      const auto& prev = layers_[e - 1];
      for (int k = 0; k < static_cast<int>(prev.size()); ++k) {
        const Node& from = prev[static_cast<std::size_t>(k)];
        if (!from.live) continue;
        for (int l = std::max(0, from.level - kMaxLevelStep); l <= std::min(levels - 1, from.level + kMaxLevelStep); ++l) {
          const double Bn = from.B + inc[l];
          const int n = (e + 1) / 2 - 1;  // this landing is hand hi's n-th next one (0 the first)
          const double L = base[hi] + Bn + correction(hi, n), Lprev = base[hi] + from.Bprev + (n > 0 ? correction(hi, n - 1) : 0.0);
          double cost = from.cost + kSlowWeight * (1.0 - level[l]);
          for (const auto& jm : jm_) {
            if (jm.hand != hi) continue;
            const double lo = jm.D - p_->forward_reach;
            if (Lprev < lo && L >= lo) cost += penalty(L - jm.D);
          }
          const int b = static_cast<int>(std::lround(Bn / q)) - bin0[e];
          if (b < 0 || b >= width[e]) continue;  // cannot happen: the bins cover every travel
          Node& to = layer[static_cast<std::size_t>(b * levels + l)];
          if (!to.live || cost < to.cost) to = Node{Bn, from.B, cost, k, true, l};
        }
      }
    }
    const auto& last = layers_[kEvents];
    int best = -1;
    for (int k = 0; k < static_cast<int>(last.size()); ++k)
      if (last[static_cast<std::size_t>(k)].live && (best < 0 || last[static_cast<std::size_t>(k)].cost < last[static_cast<std::size_t>(best)].cost)) best = k;
    if (best < 0) return 1.0;
    // Back along the chosen path: the first half cycle's factor is the one applied; the plan
    // reported is the nearest mark, its hand, and the landings of that hand up to the one
    // that takes it.
    std::array<double, kEvents + 1> Bpath{};
    std::array<int, kEvents + 1> levelPath{};
    levelPath[0] = level0;
    for (int e = kEvents, k = best; e >= 1; --e) {
      const Node& nd = layers_[e][static_cast<std::size_t>(k)];
      Bpath[e] = nd.B, levelPath[e] = nd.level;
      k = nd.prev;
    }
    const double want = level[levelPath[1]];
    // The chosen path's factors and modelled landings (without the forecast's corrections),
    // for the forecast's branch and what it shows.
    forecast_.fwd = fwd;
    forecast_.schedule.resize(kEvents);
    for (auto& m : forecast_.modelled) m.clear();
    for (int e = 1; e <= kEvents; ++e) {
      forecast_.schedule[static_cast<std::size_t>(e - 1)] = level[levelPath[e]];
      const int hi = (e % 2 == 1) ? B : A;
      forecast_.modelled[hi].push_back(base[hi] + Bpath[e]);
    }
    // Each mark's landing along the chosen path, for the decision layer: it does not reach
    // for a mark a landing early when a later one is planned to take it (Mark::planned_landing).
    // A landing planned outside [-forward_reach, back_reach] of its mark is no plan to wait for.
    for (const auto& jm : jm_) {
      int count = 0;
      bool fits = false;
      for (int e = 1; e <= kEvents; ++e) {
        if (((e % 2 == 1) ? B : A) != jm.hand) continue;
        ++count;
        const double L = base[jm.hand] + Bpath[e] + correction(jm.hand, count - 1);
        if (L >= jm.D - p_->forward_reach) {
          fits = L - jm.D <= p_->back_reach;
          break;
        }
      }
      marks[static_cast<std::size_t>(jm.index)].planned_landing = fits ? count : 0;
      if (&jm == &jm_.front()) plan_.steps = count;
    }
    const JointMark& first = jm_.front();
    plan_.mark = first.index, plan_.hand = static_cast<Hand>(first.hand);
    plan_.target_scale = want;
    return want;
  }

  double stride() const { return 0.5 * (stride_[0] + stride_[1]); }
  // The forecast's shift of hand hi's n-th next landing (the last one seen for those past it).
  double correction(int hi, int n) const {
    const auto& c = forecast_.correction[hi];
    if (c.empty()) return 0.0;
    return c[std::min(static_cast<std::size_t>(n), c.size() - 1)];
  }
  // Landings of each hand the branch crawls on for: two take ~2 s of the copy per plan.
  static constexpr std::size_t kForecastLandings = 2;
  struct Forecast {
    bool wanted = false;  // a plan was made at this step (Simulation runs the branch)
    bool replan = false;  // the branch's landings came back: plan again at the next step
    bool forced = false;  // this is the branch: follow `schedule`
    std::size_t next = 1;
    std::vector<double> schedule;                 // the plan's factor per half cycle
    std::array<std::vector<double>, 2> modelled;  // the plan's landings of each hand, along fwd
    std::array<std::vector<double>, 2> correction;  // forecast minus modelled, per landing
    Eigen::Vector2d fwd{1.0, 0.0};  // the heading the plan was made along
    ForecastLandings landings;                    // in the branch: the landings seen
    ForecastLandings given;                       // the last forecast given back
  };
  Forecast forecast_;
  double next_plan_t_ = -1;  // s: the next plan between touchdowns (-1 before the first one)

  const PlannerParams* p_;
  double scale_ = 1.0;
  Plan plan_;
  std::array<Eigen::Vector2d, 2> last_td_{};
  std::array<bool, 2> last_td_valid_{};
  std::array<bool, 2> last_reach_{};  // each hand's last landing carried a reach
  std::array<double, 2> stride_{{kBaseStride, kBaseStride}};
  std::array<int, 2> onsets_{};
  std::array<double, 2> scale_sum_{}, scale_time_{};  // integral of the factor, and time, since each hand's last landing
  double want_ = 1.0;
  std::vector<int> near_;                      // marks near the torso, scratch
  int landed_now_ = 0;                         // the hand whose landing triggered the plan
  // The plan's search. Seeded courses (200, tests/diag): levels 0.07 apart over [0.65, 1]
  // 956 of 1600 marks, 0.05 apart 931, 0.1 apart 872; any level from one half cycle to the
  // next instead of one step, 864 (at min_scale 0.75).
  static constexpr double kLevelStep = 0.07;  // between the factors on mu tried per half cycle
  static constexpr int kMaxLevels = 21;
  static constexpr int kEvents = 12;      // landings planned over (six of each hand, ~6 s)
  static constexpr double kGrid = 0.001;  // m: travel bins
  static constexpr double kInsideWeight = 100;  // 1/m^2
  static constexpr double kOutsideWeight = 10;  // 1/m
  static constexpr double kSlowWeight = 1e-3;   // per half cycle and unit of factor below 1
  struct JointMark {
    double D;  // along the heading
    int hand, index;
  };
  static constexpr int kMaxLevelStep = 1;  // levels the factor may move between half cycles
  struct Node {
    double B = 0, Bprev = 0, cost = 0;  // travel at this landing and at the one before; path cost
    int prev = -1;                      // the node it came from, in the layer before
    bool live = false;
    int level = 0;  // the factor's level over the half cycle ending at this landing
  };
  std::vector<JointMark> jm_;
  std::vector<std::vector<Node>> layers_;
};

}  // namespace crawlsim
