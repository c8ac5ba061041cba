-- The paper's second experiment (Figs. 10-11): a mark for the left hand, then one for the
-- right hand at its very next step. A plain crawl's natural landings there: left near
-- (1.460, 0.212) at 4.761 s, right near (1.613, -0.065) at 5.268 s; each mark lies 3 cm outside.
scenario{ name = "two_marks", duration = 15.0, seed = 1 }
local lx, ly = natural_landing("left", 4.5)
local rx, ry = natural_landing("right", 5.0)
mark{ id = "left_mark", x = lx, y = ly + 0.03, hand = "left" }
mark{ id = "right_mark", x = rx, y = ry - 0.03, hand = "right" }
expect.reached("left_mark", 0.03)
expect.reached("right_mark", 0.03)
expect.no_fall()
