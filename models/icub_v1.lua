-- iCub v1 on its official URDF (models/icub/iCubLegacyV1/model.urdf, robotology/icub-models,
-- CC BY-SA 4.0; models/icub/SOURCE.md): what the URDF does not say, for the crawl.
-- `scenario{ model = "icub_v1" }` selects it. The URDF gives the bodies, inertias, joint
-- frames, axes, ranges and efforts; this file gives the crawl's use of them.
-- Units: deg (fields *_deg), m, N m, N/m, s. Sources: [H] the hand-made model
-- models/icub_crawler.lua (its numbers and their sources [W]/[E]); [U] the URDF;
-- [C] this file's own choice; [M] measured, the comment says how.
return {
  name = "icub_v1",
  gravity = 9.81,  -- [H] m/s^2, as the hand-made model (a URDF states no gravity)
  urdf = "icub/iCubLegacyV1/model.urdf",  -- relative to this file

  -- The 12 joints the crawl drives: URDF angle = offset_deg + sign * crawler angle. The
  -- crawler's angles are anatomical (flexion, abduction positive; [H]). The iCub's
  -- shoulder pitch is negative forward and its knee negative in flexion [U]. Hip roll:
  -- +0.2 rad moves the left knee 44 mm outward (bench/urdf_crawl_posture, both sides),
  -- so abduction is +hip roll, although the URDF's range is -119..17 deg.
  drive = {
    left_arm  = { flexion   = { joint = "l_shoulder_pitch", sign = -1 },
                  abduction = { joint = "l_shoulder_roll",  sign =  1 },
                  distal    = { joint = "l_elbow",          sign =  1 } },
    right_arm = { flexion   = { joint = "r_shoulder_pitch", sign = -1 },
                  abduction = { joint = "r_shoulder_roll",  sign =  1 },
                  distal    = { joint = "r_elbow",          sign =  1 } },
    left_leg  = { flexion   = { joint = "l_hip_pitch", sign =  1 },
                  abduction = { joint = "l_hip_roll",  sign =  1 },
                  distal    = { joint = "l_knee",      sign = -1 } },
    right_leg = { flexion   = { joint = "r_hip_pitch", sign =  1 },
                  abduction = { joint = "r_hip_roll",  sign =  1 },
                  distal    = { joint = "r_knee",      sign = -1 } },
  },

  -- Servos and the crawl posture, in crawler angles; the ranges are the URDF's. Gains,
  -- torque limits and postures [H] (torque limits within the URDF efforts: elbow 20 and
  -- knee 30 N m are the URDF's own), except hip abduction [M]: at the hand-made 6 deg the
  -- iCub (5.5 kg legs against the hand-made 3.05) rolled -18..+36 deg and its heading
  -- swung to 58 deg in a 30 s crawl (0.078 m/s); at 12 deg the roll stays within +-7.8
  -- deg, the heading within 5 deg (-0.2 at 30 s) and the speed is 0.131 m/s. Measured at
  -- 9 / 15 deg: heading +33 / -13 deg at 30 s, so the heading is sensitive to it; 17 deg
  -- is the URDF's limit (hip roll). Command: a 30 s scenario{ model = ... } run per value.
  joints = {
    shoulder_flex = { torque_limit = 34, kp = 250, kd = 2.0, posture_deg = 66 },
    shoulder_abd  = { torque_limit = 40, kp = 150, kd = 1.5, posture_deg = 8 },
    elbow         = { torque_limit = 20, kp = 150, kd = 1.0, posture_deg = 25 },
    hip_flex      = { torque_limit = 50, kp = 150, kd = 2.0, posture_deg = 72 },
    hip_abd       = { torque_limit = 50, kp = 100, kd = 1.5, posture_deg = 12 },
    knee          = { torque_limit = 30, kp = 80,  kd = 1.0, posture_deg = 95 },
  },

  -- The controller's arm IK is planar (shoulder in the torso's x-y plane, flexion about
  -- the torso's y); the iCub's shoulder pitch axis is turned 15 deg [U]. Its four numbers
  -- (shoulder height and lateral offset, upper arm, forearm to hand) are fitted to the
  -- URDF's hand over these arm angles, the range the 30 s crawl's left arm swept [M]
  -- (flexion 35.6..84.6, abduction 1.5..24.2, elbow 21.4..87.3 deg).
  arm_model_fit_deg = { flexion = { min = 35, max = 85 }, abduction = { min = 0, max = 25 },
                        elbow = { min = 20, max = 90 } },

  -- The 20 other URDF joints are held (welded) at these URDF angles [C]: the crawl of the
  -- paper moves only shoulders, elbows, hips and knees. Every one is required.
  held_deg = {
    torso_pitch = 0, torso_roll = 0, torso_yaw = 0,
    neck_pitch = 0, neck_roll = 0, neck_yaw = 0,
    l_shoulder_yaw = 0, r_shoulder_yaw = 0,
    l_wrist_prosup = 0, l_wrist_pitch = 0, l_wrist_yaw = 0,
    r_wrist_prosup = 0, r_wrist_pitch = 0, r_wrist_yaw = 0,
    l_hip_yaw = 0, r_hip_yaw = 0,
    l_ankle_pitch = 0, l_ankle_roll = 0, r_ankle_pitch = 0, r_ankle_roll = 0,
  },

  -- Ground contact [H]: the hand-made model's spring, damper and stick-slip friction.
  contact = {
    stiffness = 2.0e4, dissipation = 150,
    tangential_stiffness = 2.0e4, tangential_dissipation = 50,
    transition_velocity = 0.05,
  },

  -- The contact spheres on named URDF links (a welded frame resolves to its body); centre
  -- at the link frame's origin + offset (link frame, m). Hands on the wrist centre (the
  -- l_hand frame), not the palm (l_gripper, 62.5 mm further): on the palm the weight
  -- needs 0.73 and 0.84 N m of wrist pitch and yaw against the URDF's 0.65 N m effort,
  -- on the wrist 0.05 (bench/urdf_crawl_posture). Radii and friction [H]. The fall
  -- spheres mirror the hand-made ones: pelvis 0.07 m below and trunk 0.07 m above the
  -- root link's origin (its z is up the trunk [U]), the head on the neck's top, the upper
  -- arm halfway from shoulder (z 0.175 in the root frame) to elbow (0.023) [U].
  sites = {
    left_hand       = { link = "l_hand",      radius = 0.025, friction = 0.995 },
    right_hand      = { link = "r_hand",      radius = 0.025, friction = 0.995 },
    left_knee       = { link = "l_lower_leg", radius = 0.035, friction = 0.5 },
    right_knee      = { link = "r_lower_leg", radius = 0.035, friction = 0.5 },
    left_foot       = { link = "l_sole",      radius = 0.03,  friction = 0.995 },
    right_foot      = { link = "r_sole",      radius = 0.03,  friction = 0.995 },
    pelvis          = { link = "root_link", offset = { x = 0, y = 0, z = -0.07 }, radius = 0.07, friction = 0.995 },
    trunk           = { link = "root_link", offset = { x = 0, y = 0, z = 0.07 },  radius = 0.08, friction = 0.995 },
    head            = { link = "head",        radius = 0.07, friction = 0.995 },
    left_upper_arm  = { link = "l_upper_arm", offset = { x = 0, y = 0, z = 0.008 }, radius = 0.03, friction = 0.995 },
    right_upper_arm = { link = "r_upper_arm", offset = { x = 0, y = 0, z = 0.008 }, radius = 0.03, friction = 0.995 },
  },
}
