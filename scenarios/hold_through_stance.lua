-- The paper's failure case (Fig. 9): the hand is kept on the mark through the whole
-- stance (tracking it with IK while the body moves on) instead of being released after
-- the touch time. Same mark as single_mark.lua.
scenario{ name = "hold_through_stance", duration = 15.0, seed = 1 }
decision.hold_through_stance = true
local x, y = natural_landing("left", 4.5)
mark{ id = "m1", x = x, y = y + 0.03, hand = "left" }
expect.reached("m1", 0.03)
