-- The sweep tests/slurm_sweep.sh runs as a Slurm array job: 4 short points over a live
-- parameter (one baseline each) and a mark offset.
sweep{
  name = "slurm",
  base = "../../scenarios/crawl_only.lua",
  duration = 2.5,
  axes = {
    { name = "cpg.mu", values = { 0.28, 0.3 } },
    { name = "dx", values = { 0.0, 0.02 } },
  },
  setup = function(p)
    for _, td in ipairs(baseline_touchdowns) do
      if td.limb == "left_arm" and td.t > 1.5 then
        mark{ id = "m", x = td.x + p.dx, y = td.y, hand = "left" }
        return
      end
    end
    error("no left landing after 1.5 s")
  end,
}
