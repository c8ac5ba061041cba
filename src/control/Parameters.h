#pragma once
// Tunable parameters of the controller, grouped as in the paper. Plain data: the
// parameter registry (params/ParamRegistry.h) gives each a name, unit, range and help.
namespace crawlsim {

// Rhythmic primitive, eqs. 1-4. The paper prints no values; its authors' later crawling work
// gives a starting point that we checked on the four coupled equations alone (tests/test_cpg.cpp).
struct CpgParams {
  double mu = 0.3;         // amplitude (rad): step length; ~±0.36 rad with couplings on
  double k_stance = 27.4;  // stance stiffness: half-period pi/sqrt(k) ≈ 0.6 s
  double k_swing = 80.6;   // swing stiffness: ≈ 0.35 s, kept fixed like infants' swing
  double b = 20;           // sharpness of the stance/swing switch of K_i
  double k = 20;           // sharpness of the slow-down while the contralateral limb swings
  double nu = 0.3;         // energy damping (convergence speed to the limit cycle)
  double beta = 5;         // extra damping near x = 0, shapes the trajectory
  double sigma = 50;       // width of that extra damping
  double c1 = 1.0;  // contralateral anti-phase coupling
  double c2 = 1.0;  // diagonal in-phase coupling
};

// How the oscillators drive the joints and lift the hands (paper, section IV).
struct GaitParams {
  double arm_scale = 1.0;    // shoulder flexion = posture - arm_scale * x
  double leg_scale = 1.0;    // hip flexion = posture - leg_scale * x
  // Swing lift, measured on the Simbody crawler (10-20 s runs of scenarios/crawl.lua):
  // with 0.5 rad the hand stayed loaded in swing (41 N mean) and slid; 1.0 rad lifts it
  // clear (EPFL's robot used +0.4 rad on a 3x slower gait). Chosen with the elbow and
  // shoulder postures by a 24-point sweep (elbow 20-30 deg, shoulder 66-70 deg).
  double elbow_lift = 1.0;    // rad added to the elbow at the start of swing
  double abd_lift = 0.2;      // rad added to shoulder abduction (EPFL: ~+0.2 rad)
  double lift_sharpness = 20; // s/rad: the lift switches on with swing (like b of eq. 3)
  // A linear fade let the hand touch mid-swing and bounce (2 contacts a step); the fade
  // 1 - (1 - f)^p with p = 6 keeps it up until late swing and still lands it smoothly.
  double lift_shape = 6;         // p of the fade: > 1 keeps the hand up longer
  double start_amplitude = 1.0;  // fraction of the limit cycle the oscillators start on
};

// Discrete primitive, eq. 5.
struct DiscreteParams {
  // 1/s: critically damped, 95 % of a step in ~4.7/gamma = 0.19 s, so a reach started
  // early in swing (~0.3 s before touchdown) is mostly done when the hand lands.
  // (EPFL's real iCub used 5 on a 3x slower gait.)
  double gamma = 25;
  double max_delta = 0.6;  // rad: bound on |u - g| (the paper's speed warning)
};

// Decision layer, paper Fig. 2 and section IV.
struct DecisionParams {
  double reach_window_start = 0.15;  // swing progress (0..1) before which no reach starts
  // ... and after which it is too late this swing. A reach started in the last ~0.15 s
  // before the hand lands cannot move it (the primitive needs ~0.19 s): on 100 seeded courses
  // (tests/diag, course configuration, window end 0.85) 77 of 661 reaches began that late,
  // for marks the IK took only at the end of the swing, and 4 % of them touched down within
  // 3 cm (92 % of those begun 0.25-0.35 s ahead). Seeded courses reached within 3 cm, seeds
  // 1-200 / 201-400: 0.85 967 / 962 of 1600, 0.5 1010 / -, 0.45 1020 / -, 0.4 1025 / 999,
  // 0.3 502 of 800 (seeds 1-100, 0.4: 524). The default sweeps (mark_offsets, mark_envelope,
  // mark_envelope_planned) reach as many points either way.
  double reach_window_end = 0.4;
  // s of continuous contact within the radius = reached. The paper's 0.5 s was "half of"
  // the phase its hand was down; here a hand is down 0.70 s of a 1.024 s cycle
  // (crawl_only.lua, every stance after 3 s), so half of it is 0.35 s. 0.5 s left a hand
  // planted 0.49 s behind its natural landing unreached.
  double touch_time = 0.35;
  // m: a hand this close above the ground still rests on its mark (the touch time goes
  // on). Its load passes through ~0 mid-stance while the other diagonal carries the body:
  // on 10 seeded courses 17 of 31 reaches broke contact, 7 of them without the hand
  // rising 3 mm (tests/CourseRun.h). 3 mm is the contact's static sinking under a quarter
  // of the weight: the hand is on the ground at the contact model's resolution.
  double rest_gap = 0.003;
  double reach_distance = 0.12;      // m: max horizontal distance mark - natural landing
  // m: a held or planted hand is aimed this far below the surface (0.005 m: 12 of 50
  // marks within 3 cm of a natural landing had the hand within 1 cm of its touchdown point
  // until lift-off, median 1.35 cm; 0.01 m: 12 of 50, median 1.19 cm, all 50 reached)
  double press_depth = 0.01;
  bool aim_at_ground = false;        // on: IK aims at the mark on the ground; off: at the natural landing height
  bool freeze_on_touchdown = true;   // on: at touchdown the discrete goal becomes its current output
  // On: from touchdown to the start of swing the arm's IK keeps the hand on its touchdown
  // point from the measured torso pose (the frozen goal of freeze_on_touchdown let a right
  // hand 1.5 cm off its landing slide 7.6 cm as its load fell); the goal is released at
  // swing. Off: freeze_on_touchdown, released after the touch time. Off by default: on, the
  // median slide of 50 reaches fell from 2.1 to 1.4 cm, but two_marks.lua lost its second
  // mark (touched 2.4 cm off, slid out after 0.2 s) and a stepping-stones course fell.
  bool anchor_stance = false;
  bool anchor_nominal = true;        // on: that IK uses the torso going straight on from touchdown; off: the measured torso
  double anchor_lead = 1;            // fraction of the primitive's lag (4/gamma x rate) the anchored goal leads by
  // Fraction of the friction cone a hand planted on a mark may be pushed with by its shoulder
  // flexion and abduction servos, touchdown to swing (control/StanceGrip.h; 0: off). 10
  // seeded courses x 4 (seeds 1-40, planner and heading.follow_marks on): off, 124 of 320
  // reached and 11 of 196 reaches slid <= 1 cm (median 2.45 cm); 0.2: 139, 128 of 193;
  // 0.3: 164, 144 of 221; 0.4: 170, 157 of 219 (median 0.73 cm); 0.5: 166, 140 of 211; 0.7:
  // 153; 1.0: 152, 44 of 201 and a fall. Flexion alone at 0.4: 175, 125 of 224.
  double grip = 0.4;
  // N: a gripped hand whose load falls below this is held where it last rested above it: its
  // arm's three joints at the IK of that point from the measured torso pose, instead of a limp
  // shoulder the body drags along (0: off). Mid-stance the other diagonal carries the body and
  // a planted hand's load passes through ~0. Seeds 1-50, course configuration, 5 N (README
  // "A hover hold, and the step, for the palm"): on models/icub_crawler_palm.lua at a 1 ms
  // step the centre within 1 cm until lift-off in 282 of 392 reaches (82 of 386 off), 364
  // of 400 marks reached (355). Off by default: on the ball hand at 3 ms, 17 of 386 (5 off)
  // and 380 of 400 reached (383); its centre moves by its roll.
  double hover_hold = 0;
  // Sensory feedback into the rhythm (the paper's section VI: "sensory feedback may be added
  // easily to the motor primitives"): a gripped hand whose mark is reached and whose load is
  // gone (below hover_hold: it acts only with the hover hold on) in the second half of its
  // arm's stance (x > 0) starts that arm's swing (Cpg::startSwing). Without it the arm
  // hovers the hand while the body moves on over it, and the hover's bumps drag it: the
  // late-stance slides (README "A swing on unloading"). A hand not on a mark never sees it:
  // a plain crawl stays the rhythm's.
  bool swing_on_unload = false;
  double reach_slack = 0.03;         // m: targets this far beyond the arm are aimed at full reach
  // m: a target no posture inside the joint ranges meets exactly (a mark inward of the
  // abduction stop at 0: on seeded courses every mark 4-6 cm inward of its hand's track
  // was refused by an exact IK) is aimed at the closest posture that does, when that puts
  // the hand this near. Half the default mark radius: the hand still lands inside it.
  double ik_tolerance = 0.015;
  double update_dt = 0.005;          // s between IK goal updates
  bool hold_through_stance = false;  // on: keep the hand on the mark through stance (Fig. 9)
  bool landing_calibration = true;   // on: correct IK aims by the natural steps' landing error
  double calibration_gain = 0.5;     // weight of the newest natural step in that correction
  // Reach safety check (the paper's proposed ZMP control): on, it skips a reach when the centre
  // of mass, predicted to the moment the other hand comes down again, would lie less than
  // safety_margin inside the support polygon of the mark and the knees
  // (DecisionLayer::calcReachSupport). Negative: the trot balances dynamically, a natural
  // step has the COM ~1 cm outside that polygon then; in the falls sweep
  // (scenarios/sweeps/reach_safety.lua) reaches beyond -6 cm fell, none within was lost.
  bool safety_check = true;
  double safety_margin = -0.06;      // m
};

// Heading hold (control/HeadingControl.h): a left/right asymmetry of the legs' stride.
struct HeadingParams {
  // On: steer to `target` always; off: only while the run has marks (a plain crawl's joint
  // targets then stay the purely rhythmic ones, bit for bit).
  bool hold = false;
  double target = 0;           // deg, relative to the heading at t = 0 (> 0: left)
  double gain = 1.0;           // steer per rad of heading error
  double max_steer = 0.3;      // bound on the stride asymmetry (fraction of the amplitude)
  double max_steer_rate = 1.0; // 1/s: how fast the asymmetry may change
  double filter_time = 0.5;    // s: low-pass of the measured heading (half a gait cycle)
  // On: heading.target is relative to the heading the crawl went on over its last whole gait
  // cycle before the hold engaged (a reach, or t = 0 with heading.hold), not to the heading
  // at t = 0. A crawl's start can turn it for good: the firm palm crawler's (1 ms) goes on at
  // +3.9 deg, so held to its t = 0 heading it turned 5.7 deg off a plain crawl after a reach.
  bool keep_prior = false;
  // On: while marks lie ahead, the target is the yaw toward the course they lay out
  // (control/CourseGuide.h); heading.target holds when none does. Off by default: on
  // two_marks.lua (marks 3 cm outward of two natural landings) steering to each mark's line
  // weaved the torso and the second hand left its mark 0.004 s before the touch time.
  bool follow_marks = false;
  // m ahead of the torso the guide aims at, and the steer per rad of heading error while it
  // does. The guide's pure pursuit closes a loop on the torso's lateral position through the
  // heading hold's lag (~1/(gain x 0.4 rad/s) s): at 0.6 m and 1.0 the torso swung 0.2 m left
  // and back over ~3 m on seeded course 1, and marks lay more than 6 cm beside their closest
  // natural landing in 22 % of cases (100 seeded courses). Seeded courses (tests/diag, marks
  // within 3 cm, seeds 1-100 / 101-200): 0.6 m, 1.0: 524 / 501 of 800; 0.8 m, 1.0: 529 / 515;
  // 0.8 m, 1.5: 552 / 526 (seeds 201-400, run once after: 999 -> 1056 of 1600); 0.8 m, 2.0:
  // 540; 0.8 m, 2.5: 518 and a fall; 1.0 m, 2.0: 525; 0.4 m, 1.0: 491; 0.9 m, 1.0: 504.
  double lookahead = 0.8;
  double follow_gain = 1.5;
  // rad of hip abduction stride per unit of steer. At the full steer (0.3; heading.hold,
  // target -90) the flexion asymmetry alone turned the crawl -12.6 deg from 2 s to 12 s,
  // with 0.5 rad of sway per unit -71.0 deg (Course.HipSwayTurnsTheCrawlFasterThan...).
  double hip_sway = 0.5;
  // Fraction of the hip flexion amplitude per unit of steer (the stride asymmetry; 0: steer
  // by hip_sway alone). On the firm palm crawler (models/icub_crawler_palm_firm.lua, 1 ms) a
  // held steer of +0.1 turned the crawl -0.5 deg in 5 s with it at 1 and +12.5 deg with it at
  // 0: the stride turns it against the steer (Course.OnTheFirmPalmTheHipSwayAloneTurnsThe...;
  // with the pad at 6e4 / 1e5 N/m -7.7 / -10.9 and +12.6 / +16.4 deg).
  double flex_stride = 1.0;
  // The crab step (control/CrabStep.h), while the course guide steers: rad of abduction
  // sweep per m the torso lies beside the line that puts the next mark (crab_outward outward
  // of) its hand's natural track (0: off), its bound, how fast it may change, and the legs'
  // share of it (the arms take 1). Seeded courses (tests/diag, marks within 3 cm, seeds 1-100
  // / 101-200 / 201-400): off 686 / 682 / 1351 of 800 / 800 / 1600; gain 2, outward 0.015 m,
  // engaged from the start: 754 / 742 / 1498, no fall. Tuned engaged from the first reach
  // (seeds 1-100, outward 0.015): gain 1 707, 2 737, 3 722, 4 739 and a fall, 8 694 (0.03:
  // 645 and a fall; 0: 676, the marks 2.2 cm inward of their landings on average against 1.6
  // off); gain 2, outward 0: 721, 0.025: 722. Gain 8 with the legs' share 0: 679, with the
  // bound 0.15: 707; gain 4 with it: 723 and a fall. A crab of 0.1 moves the torso ~3 cm
  // across per cycle (Course.TheCrabStepMovesTheTorsoSidewaysAtTheCrawlsSpeed).
  double crab_gain = 2.0;
  double crab_max = 0.25;
  double crab_rate = 2.0;  // rad/s
  double crab_legs = 0.3;
  double crab_outward = 0.015;  // m
  // rad (> 0: to the left): a crab held whatever the guide says (0: the guide's). At 0.1, heading held,
  // the plain crawl moved 0.25 m to its left over 10 s at its forward speed (legs' share 0.3).
  double crab = 0;
};

// Gait adaptation before a mark (control/StepPlanner.h).
struct PlannerParams {
  // On: shorten the strides before a mark so a natural landing meets it. Off by default:
  // on single_mark.lua it took the mark one step later than the plain gait would have, and
  // on, HandPlacement.RobustToMarkOffsets fell from 13 to 9 of 18 (marks within 3 cm of a
  // natural landing; on the old 2 ms explicit default). On a course of marks laid ahead it
  // helps: with heading.follow_marks 31 of 80 against 27 by default (10 seeded courses, the
  // 3 ms default; scenarios/stepping_stones.lua turns both on).
  bool enabled = false;
  double horizon = 1.5;      // m ahead of the torso a mark starts being planned for
  // Lowest factor on cpg.mu. With the joint plan and max_rate 0.25, on 200 seeded courses
  // (tests/diag, course configuration): 0.75 919 of 1600 marks, 0.7 931, 0.65 956 (six
  // levels over [min_scale, 1]), 0.6 896 (seven, 0.07 apart). Planned a mark at a time
  // before, 0.75 was best (0.65 110 of 320 on seeds 1-40 against 124).
  double min_scale = 0.65;
  double forward_reach = 0.01;  // m the reach may still add forward of a natural landing (issue 12: +1..+3 cm)
  double back_reach = 0.06;     // m the reach may take a mark behind a natural landing
  // m: a planned landing 0..2 aim_behind beyond its mark costs nothing (StepPlanner::plan)
  double aim_behind = 0.02;
  // 1/s: fastest change of that factor. A step of cpg.mu from 0.3 to 0.21 changed the very
  // next stride to 0.238 m and the one after to 0.200 m, but a factor switched at each
  // half cycle at 1/s made the crawl stumble (StepPlanner.h). 200 seeded courses: 0.15 908
  // of 1600, 0.25 919, 0.35 881, 0.5 904, 1.0 858 (min_scale 0.75).
  double max_rate = 0.25;
  // On: each plan is made again with the landings a copy of the run, crawled on with the
  // plan's factors, shows (StepPlanner's forecast, Simulation::step), and plans are also made
  // between touchdowns, every replan_period. Off: the plan's own model alone, at touchdowns.
  // Seeded courses (tests/diag, seeds 1-100, marks within 3 cm): off 552 of 800; at
  // touchdowns only 604; also once 0.25 / 0.17 s after each 633 / 639; every 0.17 s 647,
  // every 0.1 s 639 and a fall. Two landings of each hand forecast: three gave 601, a second forecast
  // after the corrected plan 590 (at touchdowns only). It costs a copy crawling ~2 s per plan.
  bool forecast = true;
  double replan_period = 0.17;  // s
  // Fraction of a reach's forward touchdown error in the forecast's copy added to its aim, at
  // each forecast before the reach begins (StepPlanner::correctReachAims; 0: off). Seeded
  // courses (tests/diag, marks within 3 cm, seeds 1-100 / 101-200 / 201-400): off 647 / 646
  // / 1290 of 800 / 800 / 1600, 0.5 686 / 682 / 1351 (reaches that slid <= 1 cm on the
  // ground 84.5 -> 87.1 % on seeds 1-200). Corrected across the heading as well (world x and
  // y, each within 4 cm), 0.5 gave 663 / 666 / 1324, but 20 % of reaches slid more than 1 cm
  // (14 % off): the copies' touchdowns lay inward, and a hand aimed 2 cm further outward
  // slid in 39 % of stances. Across only: 643 of 800 (seeds 101-200). Both axes and also
  // after the reach began, gain 1.0 / 0.3: 653 / 675 of 800 (seeds 1-100).
  double aim_gain = 0.5;
};

struct ControllerParams {
  CpgParams cpg;
  GaitParams gait;
  DiscreteParams discrete;
  DecisionParams decision;
  HeadingParams heading;
  PlannerParams planner;
};

}  // namespace crawlsim
