-- Figure 4 of the paper: the rhythmic primitive modulated online. First the amplitude
-- (mu: step length), then the stance stiffness (k_stance: stance duration, i.e. speed).
-- Every change acts on the running oscillators, so the trajectories change smoothly.
scenario{ name = "fig4_modulation", duration = 32.0, seed = 1 }
at(8.0,  function() cpg.mu = 0.2 end)        -- shorter steps
at(14.0, function() cpg.mu = 0.3 end)        -- back
at(20.0, function() cpg.k_stance = 14.0 end) -- longer stance: slower crawl
at(26.0, function() cpg.k_stance = 27.4 end) -- back
expect.no_fall()
expect.that("the crawl keeps moving forward", function() return sim.distance() > 4.0 end)
