-- tiny_sweep.lua's 6 points at 60 s each (~0.3 s of wall time a point in Release): the
-- interrupt test signals the sweep after its first point and needs the others still to run
-- (at 5.5 s a point, ~0.03 s, the whole sweep ended between two of its polls).
sweep{
  name = "slow",
  base = "../../scenarios/crawl_only.lua",
  duration = 60.0,
  axes = {
    { name = "cpg.mu", values = { 0.28, 0.3 } },
    { name = "dx", values = { -0.02, 0.0, 0.02 } },
  },
  setup = function(p)
    for _, td in ipairs(baseline_touchdowns) do
      if td.limb == "left_arm" and td.t > 4.5 then
        mark{ id = "m", x = td.x + p.dx, y = td.y, hand = "left" }
        return
      end
    end
  end,
}
