-- The study the paper left as future work: where around the natural hand landing can a
-- mark be, and still be reached within 3 cm without a fall? 11 x 5 offsets (forward -5..+5
-- cm, sideways -4..+4 cm) for each hand = 110 points, each its own 12 s run of
-- single_mark.lua's crawl with one mark, placed relative to the fifth natural landing of
-- that hand in a plain crawl (the sweep runs the base once without marks to find it).
-- The mark enters the run one gait cycle (1 s) before that landing, so every point's run
-- up to then is the plain crawl: the sweep runs that prefix once per thread and branches.
sweep{
  name = "mark_offsets",
  base = "../crawl_only.lua",
  duration = 12.0,
  axes = {
    { name = "hand", values = { "left", "right" } },
    { name = "dx", values = range(-0.05, 0.05, 0.01) },
    { name = "dy", values = range(-0.04, 0.04, 0.02) },
  },
  setup = function(p)
    require("helpers").mark_near_landing(p, baseline_touchdowns, 1.0)
  end,
}
