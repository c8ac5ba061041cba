-- Baseline of the paper's first experiment (Figs. 7-8, second row): crawling only, same
-- duration and seed as single_mark.lua, so the two can be compared sample by sample.
scenario{ name = "crawl_only", duration = 15.0, seed = 1 }
expect.no_fall()
expect.distance_at_least(3.0)
