-- 3 points for the `reason` column of results.csv (tests/test_mark_envelope.cpp): a mark on
-- the left hand's natural landing (reached), one 12 cm ahead and one 15 cm behind (missed).
sweep{
  name = "reason",
  base = "../../scenarios/crawl_only.lua",
  duration = 8.0,
  axes = {
    { name = "hand", values = { "left" } },
    { name = "dx", values = { -0.15, 0.0, 0.12 } },
    { name = "dy", values = { 0.0 } },
  },
  setup = function(p)
    require("helpers").mark_near_landing(p, baseline_touchdowns, 1.0)
  end,
}
