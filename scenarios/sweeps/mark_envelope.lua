-- issue 12's widened sweep: mark_offsets.lua's study over the whole neighbourhood of the
-- natural landing, -15..+15 cm forward x -9..+9 cm outward of each hand's natural landing, both in 3 cm
-- steps (the mark's radius): 11 x 7 x 2 hands = 154 points, each its own 12 s run of
-- crawl_only.lua's crawl with one mark, placed relative to that hand's first natural
-- landing after 4.5 s (left) / 5.0 s (right) in a plain crawl; the mark enters the run
-- one gait cycle (1 s) before that landing (helpers.mark_near_landing), as in
-- mark_offsets.lua. The envelope that kinematics and the safety check predict for these
-- points, and how each point fared against it: tests/MarkEnvelope.h,
-- tests/pending/test_mark_envelope.cpp, docs/sweep_mark_envelope/README.md.
sweep{
  name = "mark_envelope",
  base = "../crawl_only.lua",
  duration = 12.0,
  axes = {
    { name = "hand", values = { "left", "right" } },
    { name = "dx", values = range(-0.15, 0.15, 0.03) },
    { name = "dy", values = range(-0.09, 0.09, 0.03) },
  },
  setup = function(p)
    require("helpers").mark_near_landing(p, baseline_touchdowns, 1.0)
  end,
}
