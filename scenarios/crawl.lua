-- The plain crawl: the four-oscillator CPG alone, no marks.
scenario{ name = "crawl", duration = 10.0, seed = 1 }
