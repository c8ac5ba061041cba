-- The study the paper left as future work: where around the natural hand landing can a
-- mark be, and still be reached within 3 cm without a fall? 11 x 5 offsets (forward -5..+5
-- cm, sideways -4..+4 cm) for each hand = 110 points, each its own 12 s run of
-- single_mark.lua's crawl with one mark, placed relative to the fifth natural landing of
-- that hand in a plain crawl (the sweep runs the base once without marks to find it).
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
    local limb, after = p.hand .. "_arm", (p.hand == "left") and 4.5 or 5.0
    for _, td in ipairs(baseline_touchdowns) do
      if td.limb == limb and td.t > after then
        -- outward is +y for the left hand, -y for the right one
        local out = (p.hand == "left") and 1 or -1
        mark{ id = "m", x = td.x + p.dx, y = td.y + out * p.dy, hand = p.hand }
        return
      end
    end
    error("no natural landing of the " .. p.hand .. " hand after " .. after .. " s")
  end,
}
