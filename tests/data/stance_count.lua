-- Counts stance onsets (on("stance")): the same number under `crawlsim run` and in the REPL.
scenario{ name = "stance_count", duration = 5.0 }
stance_events = 0
on("stance", function(limb) stance_events = stance_events + 1 end)
at(5.0, function() print("stance_events", stance_events) end)
