-- The reach safety check (issue 7, the paper's proposed ZMP control): far marks, with and
-- without it. decision.reach_distance is widened to 0.3 m so that the decision layer
-- attempts marks up to 15 cm behind or ahead of the natural landing, which the default
-- 0.12 m would mostly refuse: 7 x 7 offsets (forward and outward -15..+15 cm) for each hand,
-- each with decision.safety_check off and on = 196 points, 12 s runs of single_mark.lua's
-- crawl with one mark placed relative to the fifth natural landing of that hand.
sweep{
  name = "reach_safety",
  base = "../crawl_only.lua",
  duration = 12.0,
  axes = {
    { name = "decision.safety_check", values = { false, true } },
    { name = "decision.reach_distance", values = { 0.3 } },
    { name = "hand", values = { "left", "right" } },
    { name = "dx", values = range(-0.15, 0.15, 0.05) },
    { name = "dy", values = range(-0.15, 0.15, 0.05) },
  },
  setup = function(p)
    require("helpers").mark_near_landing(p, baseline_touchdowns)
  end,
}
