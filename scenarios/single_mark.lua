-- The paper's first experiment (Figs. 7-8): while crawling, put the left hand on a mark.
-- The mark lies 3 cm outside the left hand's fifth natural landing (a plain crawl lands it
-- near x = 1.460, y = 0.212 m at t = 4.761 s), so the arm must abduct to reach it.
scenario{ name = "single_mark", duration = 15.0, seed = 1 }
local x, y = natural_landing("left", 4.5)
mark{ id = "m1", x = x, y = y + 0.03, hand = "left" }
expect.reached("m1", 0.03)
expect.no_fall()
