-- The paper's first experiment (Figs. 7-8): while crawling, put the left hand on a mark.
-- The mark lies 3 cm outside the left hand's fifth natural landing (crawl_only.lua lands
-- it at x = 1.442, y = 0.204 m at t = 4.76 s), so the arm must abduct to reach it.
scenario{ name = "single_mark", duration = 15.0, seed = 1 }
mark{ id = "m1", x = 1.442, y = 0.234, hand = "left" }
expect.reached("m1", 0.03)
expect.no_fall()
