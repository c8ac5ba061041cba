-- Helpers for scenarios: `local helpers = require "helpers"` (modules load from this
-- folder only, scenarios/lib/).
local helpers = {}

-- Where crawl_only.lua (seed 1) puts the hands down on their own: the left hand near
-- t = 4.76 s, the right hand near t = 5.27 s. Marks within ~2 cm of these are reached.
helpers.natural_landing = {
  left = { x = 1.442, y = 0.204, t = 4.76 },
  right = { x = 1.597, y = -0.075, t = 5.27 },
}

-- |a - b| <= tol
function helpers.near(a, b, tol)
  return a ~= nil and b ~= nil and math.abs(a - b) <= tol
end

-- For sweeps (scenarios/sweeps/): a mark for point p = { hand, dx, dy } placed dx forward
-- and dy outward (+y for the left hand, -y for the right) of that hand's first natural
-- landing after its fifth step (t > 4.5 s left, 5.0 s right) in the sweep's baseline crawl.
function helpers.mark_near_landing(p, touchdowns)
  local limb, after = p.hand .. "_arm", (p.hand == "left") and 4.5 or 5.0
  for _, td in ipairs(touchdowns) do
    if td.limb == limb and td.t > after then
      local out = (p.hand == "left") and 1 or -1
      mark{ id = "m", x = td.x + p.dx, y = td.y + out * p.dy, hand = p.hand }
      return
    end
  end
  error("no natural landing of the " .. p.hand .. " hand after " .. after .. " s")
end

return helpers
