-- Fig. 6 with a real demand: the left hand's mark lies 6 cm behind its fifth natural
-- landing, so the discrete primitive pulls the shoulder's flexion back by ~0.4 rad against
-- a rhythmic swing of 0.74..1.49 rad (single_mark.lua's 3 cm outward mark needs ~0.02 rad
-- of flexion; the paper's Fig. 6 shows a 1.5 rad demand against a 1.0 rad rhythmic value).
-- tests/test_figures.cpp checks the size of the correction in trajectory.csv.
--   tools/plot_trajectory.py superposition out/fig6_large_correction/trajectory.csv --arm left --t0 3 --t1 7 --out fig6.png
scenario{ name = "fig6_large_correction", duration = 8.0, seed = 1 }
local x, y = natural_landing("left", 4.5)
mark{ id = "behind", x = x - 0.06, y = y, hand = "left" }
expect.reached("behind", 0.03)
expect.no_fall()
