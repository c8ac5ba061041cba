scenario{ name = "callback_error", duration = 3.0 }
at(1.0, function()
  local t = nil
  return t.field   -- line 4: indexing nil
end)
