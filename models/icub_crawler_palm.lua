-- The hand-made crawler (models/icub_crawler.lua) with a palm: each hand is its own body on
-- a free ball wrist at the hand's contact centre, and its palm resists turning against the
-- ground (issue 12: a hand planted on a mark stays where it landed). Everything else is
-- icub_crawler's. `scenario{ model = "icub_crawler_palm" }` selects it.
-- Sources as in icub_crawler.lua: [W] the Webots crawling model, [C] crawlsim's choice.
return {
  base = "icub_crawler",
  name = "icub_crawler_palm",
  contact = {
    -- [C] The iCub's palm is ~0.06 m long (its hand ~0.07 m from the wrist, [W]): a palm
    -- flat on the ground turns only once the torque on it passes its load times half that.
    palm_length = 0.06,
    -- [W] the hand's 0.25 kg of the forearm's 1.0 kg (forearm 0.75 + hand 0.25).
    hand_mass = 0.25,
  },
}
