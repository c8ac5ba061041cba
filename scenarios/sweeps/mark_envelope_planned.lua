-- issue 12's widened sweep on the course configuration: mark_envelope.lua's grid (-15..+15 cm
-- forward x -9..+9 cm outward of each hand's natural landing, 3 cm steps, 154 points of 12 s),
-- with the step planner and the course guide on (as stepping_stones.lua sets them) and each
-- mark known 2 s before the landing it is laid beside (the issue: "marks known at least 2 s
-- ahead"). mark_envelope.lua keeps the default controller and 1 s, so the two maps compare the
-- arm alone with the gait adaptation. Results: docs/sweep_mark_envelope_planned/.
sweep{
  name = "mark_envelope_planned",
  base = "../crawl_only.lua",
  duration = 12.0,
  axes = {
    { name = "hand", values = { "left", "right" } },
    { name = "dx", values = range(-0.15, 0.15, 0.03) },
    { name = "dy", values = range(-0.09, 0.09, 0.03) },
  },
  setup = function(p)
    planner.enabled = true
    heading.follow_marks = true
    require("helpers").mark_near_landing(p, baseline_touchdowns, 2.0)
  end,
}
