-- A scripted release rule: the hand lets go of the mark 0.3 s after touchdown. The paper's
-- rule releases once the touch time has elapsed (decision.touch_time, here 0.2 s so that
-- the mark counts as reached before the release), i.e. 0.2 s after touchdown; with the
-- override the release comes 0.3 s after touchdown. The mark lies 1 cm from the left
-- hand's natural landing in a plain crawl (near (1.460, 0.212) at t = 4.761 s).
local helpers = require "helpers"   -- scenarios/lib/helpers.lua
local land = helpers.natural_landing.left

scenario{ name = "quick_release", duration = 7.0, seed = 1 }
decision.touch_time = 0.2
mark{ id = "m1", x = land.x, y = land.y + 0.01, hand = "left" }

rules.release = function(mark, hand, contact_time)
  return contact_time >= 0.3
end

local released_at
on("released", function(id, hand) if id == "m1" and not released_at then released_at = sim.time end end)

expect.reached("m1", 0.03)
expect.that("m1 released 0.3 s after touchdown (the override took effect)", function()
  local m = sim.mark("m1")
  if not (m.touchdown_s and m.released_s) then return false end
  local held = m.released_s - m.touchdown_s
  print(string.format("quick_release: touchdown %.3f s, released %.3f s, held %.3f s", m.touchdown_s, m.released_s, held))
  return helpers.near(held, 0.3, 0.02) and released_at == m.released_s
end)
expect.no_fall()
