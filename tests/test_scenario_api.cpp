// The scenario API beyond the CLI contract: scriptable decision rules (rules.*), event
// callbacks (on()), sim.events() and the extra fields of sim.mark(). Each test writes a
// small scenario to a temporary folder and runs the crawlsim executable on it.
#include <gtest/gtest.h>

#include "support/PlainCrawl.h"
#include "support/Process.h"
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <string>

#include "ModelLoader.h"

namespace fs = std::filesystem;

namespace {

using Run = crawlsim::test::CommandResult;

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("crawlsim_api_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Writes `script` to a scratch folder and runs it: crawlsim run FILE --quiet --out DIR.
Run runScript(const std::string& name, const std::string& script, const std::string& extra = "") {
  const fs::path d = scratch(name);
  const fs::path file = d / (name + ".lua");
  std::ofstream(file) << script;
  const std::string cmd =
      std::string(CRAWLSIM_EXE) + " run " + file.string() + " --quiet --out " + (d / "out").string() + " " + extra;
  return crawlsim::test::runShell(cmd);
}

bool has(const Run& r, const std::string& s) { return r.output.find(s) != std::string::npos; }

// A mark 1 cm outside the left hand's natural landing (its first after 4.5 s, near t =
// 4.76 s) in a plain crawl, taken from that crawl.
std::string leftMark() {
  static const crawlsim::Touchdown land =
      crawlsim::test::findPlainCrawlTouchdown(crawlsim::loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua"), "left_arm", 4.5);
  return fmt::format("mark{{ id = \"m1\", x = {:.17g}, y = {:.17g}, hand = \"left\" }}\n", land.x, land.y + 0.01);
}

}  // namespace

TEST(ScenarioRules, ChooseHandErrorIsExit2WithTimeAndLine) {
  auto r = runScript("rule_error", std::string("scenario{ name = \"rule_error\", duration = 6 }\n") + leftMark() +
                                       "rules.choose_hand = function(mark)\n"
                                       "  error(\"no hand for \" .. mark.id)   -- line 4\n"
                                       "end\n");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "rules.choose_hand at t=")) << r.output;
  EXPECT_TRUE(has(r, "rule_error.lua:4: no hand for m1")) << r.output;
  EXPECT_TRUE(has(r, "stack traceback")) << r.output;
}

TEST(ScenarioRules, WrongReturnTypesAreExit2) {
  auto hand = runScript("rule_badhand", std::string("scenario{ name = \"x\", duration = 6 }\n") + leftMark() +
                                            "rules.choose_hand = function() return \"middle\" end\n");
  EXPECT_EQ(hand.code, 2) << hand.output;
  EXPECT_TRUE(has(hand, "rules.choose_hand must return \"left\", \"right\" or nil")) << hand.output;
  EXPECT_TRUE(has(hand, "got \"middle\"")) << hand.output;
  auto rel = runScript("rule_badrelease", std::string("scenario{ name = \"x\", duration = 6 }\n") + leftMark() +
                                              "rules.release = function() return 1 end\n");
  EXPECT_EQ(rel.code, 2) << rel.output;
  EXPECT_TRUE(has(rel, "rules.release at t=")) << rel.output;
  EXPECT_TRUE(has(rel, "must return a boolean (or nil for the default rule), got number")) << rel.output;
}

TEST(ScenarioRules, UnknownRuleAndNonFunctionAreRefused) {
  auto unknown = runScript("rule_unknown", "rules.chose_hand = function() return \"left\" end\n");
  EXPECT_EQ(unknown.code, 2) << unknown.output;
  EXPECT_TRUE(has(unknown, "unknown rule rules.chose_hand (did you mean rules.choose_hand?)")) << unknown.output;
  auto notfn = runScript("rule_notfn", "rules.release = 0.3\n");
  EXPECT_EQ(notfn.code, 2) << notfn.output;
  EXPECT_TRUE(has(notfn, "rules.release must be a function or nil (the default rule), got number")) << notfn.output;
}

TEST(ScenarioRules, NilRestoresTheDefaultRule) {
  // The override would send the right hand (which cannot reach this mark); assigning nil
  // brings back the paper's rule: the mark's own hand, the left one.
  auto r = runScript("rule_nil", std::string("scenario{ name = \"rule_nil\", duration = 6 }\n") + leftMark() +
                                     "rules.choose_hand = function() return \"right\" end\n"
                                     "assert(type(rules.choose_hand) == \"function\")\n"
                                     "rules.choose_hand = nil\n"
                                     "assert(rules.choose_hand == nil)\n"
                                     "expect.reached(\"m1\", 0.03)\n"
                                     "expect.that(\"left hand\", function() return sim.mark(\"m1\").hand == \"left\" end)\n");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(ScenarioRules, RuleSetInsideACallbackAndNilFallsBack) {
  // can_start_reach vetoes every reach until t = 3 s, then returns nil (= the default).
  auto r = runScript("rule_live", std::string("scenario{ name = \"rule_live\", duration = 6 }\n") + leftMark() +
                                      "local bad_args = 0\n"
                                      "at(0.5, function()\n"
                                      "  rules.can_start_reach = function(hand, progress)\n"
                                      "    if (hand ~= 'left' and hand ~= 'right') or progress < -1 or progress > 1 then\n"
                                      "      bad_args = bad_args + 1 end\n"
                                      "    if sim.time < 3 then return false end\n"
                                      "    return nil\n"
                                      "  end\n"
                                      "end)\n"
                                      "expect.reached(\"m1\", 0.03)\n"
                                      "expect.that(\"arguments\", function() return bad_args == 0 end)\n");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(ScenarioRules, IsReachableFalseMeansNoReach) {
  auto r = runScript("rule_unreachable", std::string("scenario{ name = \"x\", duration = 6 }\n") + leftMark() +
                                             "local asked = 0\n"
                                             "rules.is_reachable = function(mark, hand)\n"
                                             "  assert(mark.id == 'm1' and mark.radius == 0.03 and hand == 'left')\n"
                                             "  asked = asked + 1\n"
                                             "  return false\n"
                                             "end\n"
                                             "expect.that(\"asked, never started\", function()\n"
                                             "  local m = sim.mark('m1')\n"
                                             "  local reach_events = 0\n"
                                             "  for _, e in ipairs(sim.events()) do if e.event ~= 'missed' then reach_events = reach_events + 1 end end\n"
                                             "  return asked > 0 and not m.reached and m.attempts == 0 and reach_events == 0\n"
                                             "end)\n");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(ScenarioRules, ReleaseBeforeTheTouchTimeLeavesTheMarkUnreached) {
  // With the default touch time (0.5 s) a rule releasing at 0.3 s lets go first.
  auto r = runScript("rule_early", std::string("scenario{ name = \"x\", duration = 5.3 }\n") + leftMark() +
                                       "rules.release = function(mark, hand, contact_time) return contact_time >= 0.3 end\n"
                                       "expect.that(\"released early, not reached\", function()\n"
                                       "  local m = sim.mark('m1')\n"
                                       "  return not m.reached and m.released_s ~= nil\n"
                                       "    and math.abs(m.released_s - m.touchdown_s - 0.3) < 0.02\n"
                                       "end)\n");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(ScenarioEvents, ReachEventsCarryMarkHandAndError) {
  auto r = runScript("events_reach", std::string("scenario{ name = \"x\", duration = 6 }\n") + leftMark() +
                                         "local seen = {}\n"
                                         "for _, name in ipairs{'reach_start', 'touchdown', 'reached', 'released'} do\n"
                                         "  on(name, function(id, hand, err)\n"
                                         "    assert(id == 'm1' and hand == 'left' and type(err) == 'number')\n"
                                         "    seen[#seen + 1] = name\n"
                                         "    if name == 'reached' then assert(err < 0.03) end\n"
                                         "  end)\n"
                                         "end\n"
                                         "expect.that(\"order\", function()\n"
                                         "  return table.concat(seen, ',') == 'reach_start,touchdown,reached,released'\n"
                                         "end)\n"
                                         "expect.that(\"sim.events agrees\", function()\n"
                                         "  local e = sim.events()\n"
                                         "  return #e == 4 and e[3].event == 'reached' and e[3].mark == 'm1'\n"
                                         "    and e[3].t == sim.mark('m1').reached_s and e[4].detail == 'reached'\n"
                                         "end)\n");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(ScenarioEvents, StanceAndSwingAlternatePerLimb) {
  auto r = runScript("events_gait", "scenario{ name = \"x\", duration = 4 }\n"
                                    "local last, count = {}, {}\n"
                                    "local ok = true\n"
                                    "for _, ev in ipairs{'stance', 'swing'} do\n"
                                    "  on(ev, function(limb)\n"
                                    "    if last[limb] == ev then ok = false end\n"
                                    "    last[limb] = ev\n"
                                    "    count[limb] = (count[limb] or 0) + 1\n"
                                    "  end)\n"
                                    "end\n"
                                    "expect.that(\"every limb steps, alternating\", function()\n"
                                    "  for _, l in ipairs{'left_arm', 'right_arm', 'left_leg', 'right_leg'} do\n"
                                    "    if (count[l] or 0) < 4 then return false end\n"
                                    "  end\n"
                                    "  return ok\n"
                                    "end)\n");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(ScenarioEvents, FallFiresOnce) {
  auto r = runScript("events_fall", "scenario{ name = \"x\", duration = 3 }\n"
                                    "gait.arm_scale = 0 gait.leg_scale = 3 cpg.mu = 0.8\n"
                                    "local n, when = 0, nil\n"
                                    "on('fall', function(t, why) n = n + 1 when = t assert(type(why) == 'string') end)\n"
                                    "expect.that(\"one fall event\", function() return n == 1 and sim.fell() and when > 0 end)\n");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(ScenarioEvents, UnknownEventSuggestsNearest) {
  auto r = runScript("events_unknown", "on('reachd', function() end)\n");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "unknown event \"reachd\" (did you mean \"reached\"?)")) << r.output;
  auto notfn = runScript("events_notfn", "on('fall', 3)\n");
  EXPECT_EQ(notfn.code, 2) << notfn.output;
}

TEST(ScenarioEvents, CallbackErrorIsExit2WithTime) {
  auto r = runScript("events_error", "scenario{ name = \"x\", duration = 3 }\n"
                                     "on('swing', function(limb)\n"
                                     "  error('bad ' .. limb)   -- line 3\n"
                                     "end)\n");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "on(\"swing\") at t=")) << r.output;
  EXPECT_TRUE(has(r, "events_error.lua:3: bad ")) << r.output;
}

TEST(ScenarioRules, MarksCannotChangeInsideARule) {
  auto r = runScript("rule_addmark", std::string("scenario{ name = \"x\", duration = 6 }\n") + leftMark() +
                                         "rules.choose_hand = function(m) mark{ x = 3, y = 0 } return 'left' end\n");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "mark{} cannot be called inside a decision rule")) << r.output;
}

TEST(ScenarioApiMarks, RemoveMarkWhileRunning) {
  auto r = runScript("remove_mark", std::string("scenario{ name = \"x\", duration = 6 }\n") + leftMark() +
                                        "at(1.0, function() assert(remove_mark('m1')) end)\n"
                                        "expect.that(\"removed, never reached\", function()\n"
                                        "  local m = sim.mark('m1') return not m.active and not m.reached end)\n");
  EXPECT_EQ(r.code, 0) << r.output;
}
