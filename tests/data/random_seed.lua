-- The mark position depends on math.random, which the scenario seed drives.
scenario{ name = "random_seed", duration = 1.0, seed = 7 }
cpg.mu = 0.25 + 0.05 * math.random()
