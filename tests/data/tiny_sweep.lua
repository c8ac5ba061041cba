-- A 6-point sweep for the tests: a live parameter axis and a mark offset axis.
sweep{
  name = "tiny",
  base = "../../scenarios/crawl_only.lua",
  duration = 5.5,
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
