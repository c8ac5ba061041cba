scenario{ name = "nan_param", duration = 1.0 }
cpg.mu = 0/0
