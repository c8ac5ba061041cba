scenario{ name = "syntax_error", duration = 1.0 }
mark{ id = "m1", x = 0.5, y = 0.1
