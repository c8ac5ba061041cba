scenario{ name = "expect_fail", duration = 1.0 }
expect.distance_at_least(100)
