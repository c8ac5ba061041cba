scenario{ name = "runaway", duration = 1.0 }
at(0.5, function() while true do end end)
