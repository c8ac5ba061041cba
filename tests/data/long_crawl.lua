-- A 600 s crawl goes past 100 m: a long course is not a divergence (tests/test_runner.cpp).
scenario{ name = "long_crawl", duration = 600.0, log_dt = 10.0 }
expect.no_fall()
expect.distance_at_least(100)
