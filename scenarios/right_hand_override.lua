-- A scripted decision rule: the mark asks for the left hand (so the paper's default rule
-- gives it to the left hand), but rules.choose_hand sends the right hand instead. The mark
-- lies 1 cm from the right hand's natural landing of a plain crawl (near (1.613, -0.065)
-- at t = 5.268 s), out of the left hand's reach.
scenario{ name = "right_hand_override", duration = 8.0, seed = 1 }
local x, y = natural_landing("right", 5.0)
mark{ id = "m1", x = x, y = y - 0.01, hand = "left" }

rules.choose_hand = function(mark)
  if mark.id == "m1" then return "right" end
  return nil  -- any other mark: the default rule
end

expect.reached("m1", 0.03)
expect.that("m1 was taken by the right hand (the override took effect)", function()
  local m = sim.mark("m1")
  return m.reached and m.hand == "right"
end)
expect.no_fall()
