-- iCub v1 on its official URDF (models/icub/iCubLegacyV1/model.urdf, robotology/icub-models,
-- CC BY-SA 4.0; models/icub/SOURCE.md): what the URDF does not say, for the crawl.
-- A FIRST DRAFT, not read by the crawler yet (issue 15: a later step wires it in);
-- bench/urdf_crawl_posture reads it to measure the posture and the holding torques.
-- Units: rad, m, N m. Sources: [H] the hand-made model models/icub_crawler.lua (its
-- numbers and their sources [W]/[E]); [U] the URDF; [C] this file's own choice.
return {
  name = "icub_v1",
  urdf = "icub/iCubLegacyV1/model.urdf",  -- relative to models/

  -- The 12 joints the crawl drives: crawler angle c -> URDF angle = offset + sign * c.
  -- The crawler's angles are anatomical (flexion, abduction positive; [H]). The iCub's
  -- shoulder pitch is negative forward and its knee negative in flexion [U]. Hip roll:
  -- +0.2 rad moves the left knee 44 mm outward (measured on the URDF, both sides), so
  -- abduction is positive although the URDF's range is -119..17 deg: the crawl's 6 deg
  -- fits, a swing abduction over 17 deg would not.
  drive = {
    left_arm  = { flexion   = { joint = "l_shoulder_pitch", sign = -1, offset = 0 },
                  abduction = { joint = "l_shoulder_roll",  sign =  1, offset = 0 },
                  distal    = { joint = "l_elbow",          sign =  1, offset = 0 } },
    right_arm = { flexion   = { joint = "r_shoulder_pitch", sign = -1, offset = 0 },
                  abduction = { joint = "r_shoulder_roll",  sign =  1, offset = 0 },
                  distal    = { joint = "r_elbow",          sign =  1, offset = 0 } },
    left_leg  = { flexion   = { joint = "l_hip_pitch", sign =  1, offset = 0 },
                  abduction = { joint = "l_hip_roll",  sign =  1, offset = 0 },
                  distal    = { joint = "l_knee",      sign = -1, offset = 0 } },
    right_leg = { flexion   = { joint = "r_hip_pitch", sign =  1, offset = 0 },
                  abduction = { joint = "r_hip_roll",  sign =  1, offset = 0 },
                  distal    = { joint = "r_knee",      sign = -1, offset = 0 } },
  },

  -- The crawl posture in crawler angles (deg): the hand-made model's [H]
  -- (shoulder flexion 66, abduction 8, elbow 25, hip flexion 72, abduction 6, knee 95).
  posture_deg = { arm_flexion = 66, arm_abduction = 8, arm_distal = 25,
                  leg_flexion = 72, leg_abduction = 6, leg_distal = 95 },

  -- The 20 other URDF joints are held at these URDF angles (rad) [C]: the crawl of the
  -- paper moves only shoulders, elbows, hips and knees.
  held = {
    torso_pitch = 0, torso_roll = 0, torso_yaw = 0,
    neck_pitch = 0, neck_roll = 0, neck_yaw = 0,
    l_shoulder_yaw = 0, r_shoulder_yaw = 0,
    l_wrist_prosup = 0, l_wrist_pitch = 0, l_wrist_yaw = 0,
    r_wrist_prosup = 0, r_wrist_pitch = 0, r_wrist_yaw = 0,
    l_hip_yaw = 0, r_hip_yaw = 0,
    l_ankle_pitch = 0, l_ankle_roll = 0, r_ankle_pitch = 0, r_ankle_roll = 0,
  },

  -- Contact spheres on named URDF links (a welded frame such as l_gripper resolves to the
  -- body it is merged into). Centre = the link frame's origin + offset (link frame, m).
  -- Radii [H]: hand 0.025, knee pad 0.035, foot 0.03; friction [H]/[W]: hands 0.995,
  -- knee pads 0.5. Hands on the wrist centre (the l_hand frame), not the palm (l_gripper,
  -- 62.5 mm further): on the palm the weight needs 0.73 and 0.84 N m of wrist pitch and
  -- yaw against the URDF's 0.65 N m effort; on the wrist 0.05 (bench/urdf_crawl_posture).
  -- OPEN: with the wrist on the ground and the wrists held at 0, the palm frame (l_gripper)
  -- lies 35 mm below the ground: the hand must be held bent up, or the contact moved.
  contacts = {
    { site = "left_hand",  link = "l_hand",      radius = 0.025, friction = 0.995, role = "hand" },
    { site = "right_hand", link = "r_hand",      radius = 0.025, friction = 0.995, role = "hand" },
    { site = "left_knee",  link = "l_lower_leg", radius = 0.035, friction = 0.5,   role = "knee" },
    { site = "right_knee", link = "r_lower_leg", radius = 0.035, friction = 0.5,   role = "knee" },
    { site = "left_foot",  link = "l_sole",      radius = 0.03,  friction = 0.995, role = "foot" },
    { site = "right_foot", link = "r_sole",      radius = 0.03,  friction = 0.995, role = "foot" },
  },
}
