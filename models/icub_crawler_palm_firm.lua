-- The palm crawler (models/icub_crawler_palm.lua) with a firm stick-slip spring: the
-- tangential spring that stands for static friction is 2x stiffer, so a sticking contact
-- gives ~3 mm under the landing's ~130 N instead of ~6 mm (mu fn / k). Issue 12: the held
-- bar (1 cm) is read on the hand's centre, and on the palm model about half of its shift was
-- that give (README "The hand's centre, and its contact patch"). Everything else is
-- icub_crawler_palm's. It needs a 1 ms step (`scenario{ step = 0.001 }`): at the 3 ms default
-- a hand pad this stiff reached 123 of 240 course marks (README "Where the palm hand's
-- centre moves", at 1e5 N/m). Sources as in icub_crawler.lua: [C] crawlsim's choice.
return {
  base = "icub_crawler",
  name = "icub_crawler_palm_firm",
  contact = {
    palm_length = 0.06,  -- as icub_crawler_palm.lua
    hand_mass = 0.25,    -- as icub_crawler_palm.lua
    -- [C] 2x icub_crawler's 2e4 N/m, on every contact. Seeded courses, 1 ms, hover hold 2 N,
    -- swing on unloading, heading.flex_stride 0 (README "The firm palm's steering"), seeds
    -- 1-50, the tracks from a 1 ms crawl: 4e4 / 6e4 / 1e5 N/m reached 359 / 352 / 338 of
    -- 400. Dissipation scaled with sqrt(k) to keep its damping ratio (50 N·s/m at 2e4).
    tangential_stiffness = 4.0e4,
    tangential_dissipation = 50 * math.sqrt(2),
  },
}
