scenario{ name = "bad_model", duration = 1.0, model = "bad_model_file.lua" }
