-- A ground contact 1e5 times too stiff for the 1 ms explicit step: the run blows up.
scenario{ name = "diverge", duration = 3.0, model = "diverge_model.lua" }
