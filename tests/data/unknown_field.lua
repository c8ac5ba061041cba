scenario{ name = "unknown_field", duraton = 1.0 }
