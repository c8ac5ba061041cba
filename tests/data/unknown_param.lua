scenario{ name = "unknown_param", duration = 1.0 }
cpg.k_stanse = 20
