-- Stepping stones on the firm palm (issue 12): stepping_stones.lua's course (seed 1) on the
-- configuration that holds a hand where it lands (README "The firm palm's steering"): the
-- palm crawler with a firm stick-slip spring at a 1 ms step, the hover hold at 2 N, the swing
-- on unloading, the legs steering by their hips' sway alone (on this crawler their flexion
-- stride turns it the wrong way), and the heading held at the one the crawl went on before
-- its first reach (this crawl's start turns it +3.9 deg). summary.json says for each mark
-- not reached why.
local helpers = require "helpers"   -- scenarios/lib/helpers.lua

scenario{ name = "stepping_stones_firm", duration = 20.0, seed = 1, model = "icub_crawler_palm_firm", step = 0.001 }
helpers.firm_palm_course()
-- Laid after the parameters: helpers.course takes the hands' tracks from a plain crawl of
-- this model and step.
local stones = helpers.course{ seed = 1 }

helpers.expect_course(stones, "stepping_stones_firm")
