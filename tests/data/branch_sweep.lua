-- A 28-point sweep for the branching test (issue 14, part 4): two live-parameter groups of
-- marks near the natural landings, entering the run 1 s before them (mark{ from = }), so
-- each group's points branch from one shared prefix; one point adds a timer (its run
-- calls Lua), so it runs from t = 0.
sweep{
  name = "branch",
  base = "../../scenarios/crawl_only.lua",
  duration = 6.5,
  axes = {
    { name = "cpg.mu", values = { 0.28, 0.3 } },
    { name = "hand", values = { "left", "right" } },
    { name = "dx", values = { -0.03, -0.01, 0.0, 0.01, 0.02, 0.04, 0.08 } },
  },
  setup = function(p)
    require("helpers").mark_near_landing({ hand = p.hand, dx = p.dx, dy = 0 }, baseline_touchdowns, 1.0)
    if p.hand == "right" and p.dx == 0.08 and cpg.mu == 0.3 then
      at(6.0, function() decision.touch_time = decision.touch_time end)
    end
  end,
}
