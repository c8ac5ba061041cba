-- Stepping stones (issue 12): a seeded random course of 8 marks for alternating hands,
-- 0.30-0.55 m apart along the way, up to 6 cm either side of each hand's natural track
-- (a plain crawl's fifth landings, helpers.natural_landing: left y near 0.212 m, right near -0.065 m), all laid at
-- the start. summary.json says for each mark not reached why (`reason`).
local helpers = require "helpers"   -- scenarios/lib/helpers.lua

scenario{ name = "stepping_stones", duration = 20.0, seed = 1 }
local stones = helpers.course{ seed = 1 }
-- Along a course: the planner shortens the strides before each stone, and the heading
-- follows the line the stones lay out (both off by default; README, "Courses").
planner.enabled = true
heading.follow_marks = true

helpers.expect_course(stones, "stepping_stones")
