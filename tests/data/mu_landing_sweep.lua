-- Marks on each mu's own natural landing (tests/test_sweep.cpp): the left hand's first
-- landing after 4.5 s in the baseline crawl with that point's cpg.mu. The step length
-- changes with mu, so a mark placed from another mu's crawl would be missed.
sweep{
  name = "mu_landing",
  base = "../../scenarios/crawl_only.lua",
  duration = 6.5,
  axes = { { name = "cpg.mu", values = { 0.22, 0.30, 0.38 } } },
  setup = function(p)
    for _, td in ipairs(baseline_touchdowns) do
      if td.limb == "left_arm" and td.t > 4.5 then
        mark{ id = "m", x = td.x, y = td.y, hand = "left" }
        return
      end
    end
    error("no left landing after 4.5 s")
  end,
}
