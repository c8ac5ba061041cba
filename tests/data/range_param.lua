scenario{ name = "range_param", duration = 1.0 }
cpg.mu = 5
