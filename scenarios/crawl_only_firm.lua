-- crawl_only.lua on the firm palm crawler at a 1 ms step (models/icub_crawler_palm_firm.lua,
-- README "The firm palm's steering"): the plain crawl that configuration's marks are laid
-- beside (the base of scenarios/sweeps/mark_envelope_planned_firm.lua).
scenario{ name = "crawl_only_firm", duration = 15.0, seed = 1, model = "icub_crawler_palm_firm", step = 0.001 }
expect.no_fall()
expect.distance_at_least(3.0)
