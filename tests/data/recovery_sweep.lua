-- One mark at the left hand's natural landing, long enough after the reach for the
-- recovery columns (tests/test_sweep.cpp).
sweep{
  name = "recovery",
  base = "../../scenarios/crawl_only.lua",
  duration = 11.0,
  axes = { { name = "hand", values = { "left" } }, { name = "dx", values = { 0.0 } }, { name = "dy", values = { 0.0 } } },
  setup = function(p) require("helpers").mark_near_landing(p, baseline_touchdowns) end,
}
