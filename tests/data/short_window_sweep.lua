-- A run too short for the speed and recovery windows after the reach (the left hand's
-- mark is reached at about 5.25 s): those columns stay empty and `error` says why.
sweep{
  name = "short_window",
  base = "../../scenarios/crawl_only.lua",
  duration = 6.0,
  axes = { { name = "hand", values = { "left" } }, { name = "dx", values = { 0.0 } }, { name = "dy", values = { 0.0 } } },
  setup = function(p) require("helpers").mark_near_landing(p, baseline_touchdowns) end,
}
