-- mark_envelope_planned.lua on the firm palm configuration (the one whose courses hold each
-- hand on its mark; helpers.firm_palm_course, course::firmCourseParams): the same grid (-15..+15
-- cm forward x -9..+9 cm outward of each hand's natural landing, 3 cm steps, 154 points of
-- 12 s), the natural landings from the firm crawl at 1 ms, each mark known 2 s before the
-- landing it is laid beside. Results: docs/sweep_mark_envelope_planned_firm/.
sweep{
  name = "mark_envelope_planned_firm",
  base = "../crawl_only_firm.lua",
  duration = 12.0,
  axes = {
    { name = "hand", values = { "left", "right" } },
    { name = "dx", values = range(-0.15, 0.15, 0.03) },
    { name = "dy", values = range(-0.09, 0.09, 0.03) },
  },
  setup = function(p)
    local helpers = require "helpers"
    helpers.firm_palm_course()
    helpers.mark_near_landing(p, baseline_touchdowns, 2.0)
  end,
}
