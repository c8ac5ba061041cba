-- Everything sim.reset() must rewind: a timer that changes a parameter, a periodic timer,
-- a handler, a mark (tests/test_runner.cpp).
scenario{ name = "reset_probe", duration = 4.0, log_dt = 0.01 }
mark{ id = "far", x = 1.2, y = 0.25, hand = "left" }
at(1.0, function() cpg.mu = 0.25 end)
ticks = 0
every(0.5, function() ticks = ticks + 1 end)
swings = 0
on("swing", function() swings = swings + 1 end)
