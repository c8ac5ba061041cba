-- iCub-like crawler: the numbers of the iCub Webots crawling model (EPFL),
-- unless a comment says otherwise. Units: kg, m, degrees (fields *_deg), N·m, N/m, s.
-- Sources:
--   [W] iCub software repository, src/crawling/Webots/worlds/iCubCrawling.wbt (2010) and
--       its servo configuration files.
--   [U] iCub kinematics library / legacy v1 URDF (CC BY-SA 4.0), shipped in models/icub/.
--   [E] EPFL crawling code for the real iCub (2009-2010), as a guide.
--   [C] crawlsim's own choice; the comment says why.
-- Frames: the torso frame has x toward the head, y to the robot's left, z toward its back
-- (so when crawling prone, z points up). Joint angles use anatomical signs: flexion and
-- abduction positive. iCub's shoulder pitch is negative in flexion, so
-- shoulder_flex = -shoulder_pitch, and knee = -iCub knee; the ranges below are converted.
return {
  name = "icub_crawler",
  gravity = 9.81,  -- [W] m/s^2, the Webots world's

  torso = {
    pelvis_mass = 5.0,   -- [W]
    trunk_mass  = 6.25,  -- [W]
    head_mass   = 1.5,   -- [W]
    pelvis_com = { x = -0.07, y = 0, z = 0 },  -- [C] between hips and waist
    trunk_com  = { x =  0.07, y = 0, z = 0 },  -- [C] mid chest
    head_com   = { x =  0.24, y = 0, z = 0 },  -- [C] neck ~0.1 m above the shoulders (iCub CAD)
    pelvis_radius = 0.07,  -- [C] contact sphere: touching the ground is a fall
    trunk_radius  = 0.08,  -- [C]
    head_radius   = 0.07,  -- [C] iCub head is ~0.14 m wide
    shoulder_height  = 0.143,  -- [W] above torso base ([U] 0.1433)
    shoulder_lateral = 0.108,  -- [W] ([U] 0.1077)
    hip_depth   = 0.12,   -- [W] below torso base ([U] 0.1199)
    hip_lateral = 0.068,  -- [W] ([U] 0.0681)
  },

  upper_arm = { mass = 0.85, length = 0.152, radius = 0.03, com_fraction = 0.5 },  -- [W]
  -- forearm + hand as one rigid segment: 0.75 + 0.25 kg [W]; length to the hand's
  -- contact centre is contact.hand_offset; com_fraction 0.45 of it puts the hand's mass
  -- at the end [C].
  forearm   = { mass = 1.00, length = 0.182, radius = 0.025, com_fraction = 0.45 },
  thigh     = { mass = 1.2,  length = 0.24,  radius = 0.035, com_fraction = 0.5 },  -- [W]
  -- shank + foot: 1.5 + 0.35 kg [W], shank length 0.22 m [W]
  shank     = { mass = 1.85, length = 0.22,  radius = 0.03, com_fraction = 0.55 },

  contact = {
    -- [C] Padded hands and knees of a 23 kg robot: 2e4 N/m gives ~3 mm static sinking
    -- under a quarter of the weight, soft enough for the 2 ms explicit step.
    stiffness = 2.0e4,
    -- [C] ~0.2 of critical damping for a quarter of the robot's mass on that spring. The
    -- bound is the light knee pad (~0.3 kg effective): 300 gives c h / m = 2 at 2 ms and
    -- the knees chatter; 150 keeps the 10 s crawl's travel within 0.6 % of a 0.2 ms run.
    dissipation = 150,
    friction = 0.995,            -- [W] Coulomb coefficient of the Webots world
    -- [C] The paper holds the knee fixed, so the swinging knee pad slides along the
    -- ground; at 0.995 it dragged under load and the hands slipped twice as much (20 s
    -- crawl: 6.6 vs 1.4 cm per stance on the right hand). Padded knees slide: 0.5.
    knee_friction = 0.5,
    -- [C] Stick-slip friction: a tangential spring on the slip since touchdown, capped at
    -- the Coulomb force, holds a planted hand still (regularised Coulomb let it creep
    -- ~2 cm a stance at 40 N, and a stiffer regularisation needs a 5x smaller step).
    -- Same stiffness as the normal spring; ~0.2 of critical damping for a 0.5 kg hand.
    -- Sideways the hand's effective mass is ~0.1 kg: 100 made planted hands vibrate at
    -- the 2 ms step (c h / m = 2), 50 rests.
    tangential_stiffness = 2.0e4,
    tangential_dissipation = 50,
    -- used only when tangential_stiffness = 0 (regularised Coulomb)
    transition_velocity = 0.05,
    hand_radius = 0.025,   -- [C] iCub hand is ~0.05 m thick
    knee_radius = 0.035,   -- [C] knee pad, thigh radius
    foot_radius = 0.03,    -- [C]
    hand_offset = 0.182,   -- [W] forearm 0.137 + hand ~0.07 - hand_radius
    foot_offset = 0.22,    -- [W] shank length
  },

  -- Joint ranges and torque limits [W]; gains and postures [C] unless noted.
  -- Gains: a stiff position servo like the robot's (Webots P gain 10 on velocity), kept
  -- inside the stability bound of the explicit 2 ms step (kd * dt / I_min < 2; 0.42 for
  -- the elbow, I = 0.0096 kg m^2).
  joints = {
    shoulder_flex = { min_deg = -9.7, max_deg = 99.7, torque_limit = 34,
                      kp = 250, kd = 2.0,
                      -- [E] shoulder pitch -69..-80 on the real robot: the arm near vertical
                      posture_deg = 66 },
    shoulder_abd  = { min_deg = 0.0, max_deg = 160.8, torque_limit = 40,
                      kp = 150, kd = 1.5, posture_deg = 8 },   -- [C] hands under the shoulders
    elbow         = { min_deg = 5.5, max_deg = 106, torque_limit = 20,
                      kp = 150, kd = 1.0, posture_deg = 25 },  -- [E] 21..24 on the robot; [C] 25 keeps reach reserve
    hip_flex      = { min_deg = -44, max_deg = 132, torque_limit = 50,
                      kp = 150, kd = 2.0, posture_deg = 72 }, -- [E] hip pitch 60..84
    hip_abd       = { min_deg = -25, max_deg = 119, torque_limit = 50,
                      kp = 100, kd = 1.5, posture_deg = 6 },  -- [E] hip roll 0..23
    knee          = { min_deg = -23, max_deg = 125, torque_limit = 30,
                      kp = 80, kd = 1.0, posture_deg = 95 },  -- [C] shank just off the ground
  },
}
