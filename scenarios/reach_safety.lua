-- The reach safety check (the paper's proposed ZMP control) on one mark: 19 cm behind the
-- left hand's natural landing in a plain crawl (near (1.460, 0.212) at t = 4.761 s). Widening
-- decision.reach_distance lets the decision layer try it; without the check
-- (decision.safety_check = false) the robot tips forward over the planted hand once the right
-- hand lifts, and falls at t = 5.616 s. With it the reach is refused ("skipped_unsafe": the
-- centre of mass would be 8.5 cm outside the support of mark and knees) and the robot
-- crawls on. scenarios/sweeps/reach_safety.lua does this for 98 marks.
local helpers = require "helpers"
local land = helpers.natural_landing.left

scenario{ name = "reach_safety", duration = 8.0, seed = 1 }
decision.reach_distance = 0.3
mark{ id = "behind", x = land.x - 0.19, y = land.y, hand = "left" }

local refusal
on("skipped_unsafe", function(id, hand) refusal = refusal or sim.time end)

expect.no_fall()
expect.that("the safety check refused the reach", function()
  local m = sim.mark("behind")
  for _, e in ipairs(sim.events()) do
    if e.event == "skipped_unsafe" then print("reach_safety: " .. e.detail .. " at t = " .. e.t .. " s") end
  end
  return refusal ~= nil and m.unsafe_skips >= 1 and m.attempts == 0
end)
