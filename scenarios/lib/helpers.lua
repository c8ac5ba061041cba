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

return helpers
