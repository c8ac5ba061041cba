-- The paper's second experiment (Figs. 10-11): a mark for the left hand, then one for the
-- right hand at its very next step. crawl_only.lua's natural landings there: left
-- (1.442, 0.204) at 4.76 s, right (1.597, -0.075) at 5.27 s; each mark lies 3 cm outside.
scenario{ name = "two_marks", duration = 15.0, seed = 1 }
mark{ id = "left_mark", x = 1.442, y = 0.234, hand = "left" }
mark{ id = "right_mark", x = 1.597, y = -0.105, hand = "right" }
expect.reached("left_mark", 0.03)
expect.reached("right_mark", 0.03)
expect.no_fall()
