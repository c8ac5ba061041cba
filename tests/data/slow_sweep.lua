-- 6 points of 60 s of plain crawl (~0.3 s of wall time a point in Release): the interrupt
-- test signals the sweep after its first point and needs the others still to run
-- (tiny_sweep.lua's points, ~0.03 s each, all ended between two of its polls).
sweep{
  name = "slow",
  base = "../../scenarios/crawl_only.lua",
  duration = 60.0,
  axes = {
    { name = "cpg.nu", values = { 0.3, 0.32 } },
    { name = "gait.elbow_lift", values = { 0.9, 0.95, 1.0 } },
  },
}
