-- The palm crawler (models/icub_crawler_palm.lua) with a firm stick-slip spring: the
-- tangential spring that stands for static friction is 5x stiffer, so a sticking contact
-- gives ~1 mm under the landing's ~130 N instead of ~6 mm (mu fn / k). Issue 12: the held
-- bar (1 cm) is read on the hand's centre, and on the palm model about half of its shift was
-- that give (README "The hand's centre, and its contact patch"). Everything else is
-- icub_crawler_palm's. It needs a 1 ms step (`scenario{ step = 0.001 }`): at the 3 ms default
-- a hand pad this stiff reached 123 of 240 course marks (README "Where the palm hand's
-- centre moves"). Sources as in icub_crawler.lua: [C] crawlsim's choice.
return {
  base = "icub_crawler",
  name = "icub_crawler_palm_firm",
  contact = {
    palm_length = 0.06,  -- as icub_crawler_palm.lua
    hand_mass = 0.25,    -- as icub_crawler_palm.lua
    -- [C] 5x icub_crawler's 2e4 N/m, on every contact. Dissipation scaled with sqrt(k) to keep
    -- its damping ratio (50 N·s/m at 2e4).
    tangential_stiffness = 1.0e5,
    tangential_dissipation = 111.8,
  },
}
