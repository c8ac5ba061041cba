-- Helpers for scenarios: `local helpers = require "helpers"` (modules load from this
-- folder only, scenarios/lib/).
local helpers = {}

-- Where a plain crawl of this scenario puts each hand down on its own for the fifth time
-- (the first touchdown after 4.5 s left, 5.0 s right; with the defaults near 4.761 and
-- 5.268 s): helpers.natural_landing.left = { x, y, t }. Taken from natural_landing() on
-- first use, with the parameters as set then. Marks within ~2 cm of these are reached.
local fifth_step_after = { left = 4.5, right = 5.0 }
helpers.natural_landing = setmetatable({}, {
  __index = function(t, hand)
    local after = fifth_step_after[hand]
    if not after then error("helpers.natural_landing: no hand '" .. tostring(hand) .. "' (left, right)", 2) end
    local x, y, at = natural_landing(hand, after)
    local landing = { x = x, y = y, t = at }
    rawset(t, hand, landing)
    return landing
  end,
})

-- |a - b| <= tol
function helpers.near(a, b, tol)
  return a ~= nil and b ~= nil and math.abs(a - b) <= tol
end

-- For sweeps (scenarios/sweeps/): a mark for point p = { hand, dx, dy } placed dx forward
-- and dy outward (+y for the left hand, -y for the right) of that hand's first natural
-- landing after its fifth step (t > 4.5 s left, 5.0 s right) in the sweep's baseline crawl.
-- With `lead` (s) the mark enters the run that long before that landing (mark{ from = });
-- the run before it is then the plain crawl's, which a sweep shares between its points.
function helpers.mark_near_landing(p, touchdowns, lead)
  local limb, after = p.hand .. "_arm", (p.hand == "left") and 4.5 or 5.0
  for _, td in ipairs(touchdowns) do
    if td.limb == limb and td.t > after then
      local out = (p.hand == "left") and 1 or -1
      local from = lead and math.max(0, td.t - lead) or 0
      mark{ id = "m", x = td.x + p.dx, y = td.y + out * p.dy, hand = p.hand, from = from }
      return
    end
  end
  error("no natural landing of the " .. p.hand .. " hand after " .. after .. " s")
end

-- The course configuration on the firm palm crawler (README "The firm palm's steering";
-- course::firmCourseParams in the tests): the step planner and the course guide on, the
-- hover hold at 2 N, the swing on unloading, the legs steering by their hips' sway alone
-- (there the flexion stride turns the crawl against the steer), and the heading held at the
-- one the crawl went on before its first reach (this crawl's start turns it +3.9 deg). The
-- scenario names the model and its 1 ms step itself (scenario{ model =, step = }).
function helpers.firm_palm_course()
  planner.enabled = true
  heading.follow_marks = true
  decision.hover_hold = 2
  decision.swing_on_unload = true
  heading.flex_stride = 0
  heading.keep_prior = true
end

-- A seeded random course of stepping stones (issue 12), all laid at once: n marks (8 by
-- default) for alternating hands, the first at start_x, each next one gap_min..gap_max
-- further along x, each up to `side` either side of its hand's natural track (left_y,
-- right_y: where the plain crawl puts that hand). The course has its own generator (a
-- 32-bit linear congruential one), so the same seed lays the same course whatever else
-- the scenario draws. Returns the marks as { id, x, y, hand } in course order.
function helpers.course(o)
  o = o or {}
  local seed = o.seed or 1
  local n = o.n or 8
  local x = o.start_x or helpers.natural_landing.left.x
  local track = { left = o.left_y or helpers.natural_landing.left.y, right = o.right_y or helpers.natural_landing.right.y }
  local gap_min, gap_max, side = o.gap_min or 0.30, o.gap_max or 0.55, o.side or 0.06
  local hand = o.first or "left"
  -- The seed is hashed into the first state (a 32-bit integer mix): seeded straight in,
  -- consecutive seeds gave draws in arithmetic progression (the first stone of seeds 1..10
  -- all lay 4.7-5.5 cm inward of the track).
  local s = math.tointeger(seed)
  if s == nil or s < 0 then error("helpers.course: seed must be a whole number >= 0, got " .. tostring(seed), 2) end
  s = s & 0xffffffff
  s = s ~ (s >> 16); s = (s * 0x7feb352d) & 0xffffffff
  s = s ~ (s >> 15); s = (s * 0x846ca68b) & 0xffffffff
  s = s ~ (s >> 16)
  local state = s
  local function uniform(lo, hi)   -- Numerical Recipes' LCG constants
    state = (1664525 * state + 1013904223) % 4294967296
    return lo + (hi - lo) * state / 4294967296
  end
  local marks = {}
  for i = 1, n do
    local m = { id = "stone" .. i, x = x, y = track[hand] + uniform(-side, side), hand = hand }
    mark{ id = m.id, x = m.x, y = m.y, hand = m.hand }
    marks[#marks + 1] = m
    x = x + uniform(gap_min, gap_max)
    hand = (hand == "left") and "right" or "left"
  end
  return marks
end

-- The course scenarios' claims on a course from helpers.course: no fall, and the course was
-- laid as asked (n marks for alternating hands); at the end it prints "<label>: k of n marks
-- reached".
function helpers.expect_course(stones, label, n)
  n = n or 8
  local reached = 0
  on("reached", function() reached = reached + 1 end)
  expect.no_fall()
  expect.that("the course was laid: " .. n .. " marks, alternating hands", function()
    if #stones ~= n then return false end
    for i = 2, #stones do if stones[i].hand == stones[i - 1].hand then return false end end
    print(string.format("%s: %d of %d marks reached", label, reached, #stones))
    return true
  end)
end

return helpers
