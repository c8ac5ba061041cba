#include "app/SweepCommand.h"
#include "app/ScenarioSession.h"

#include <lauxlib.h>
#include <lua.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <functional>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>
#include <type_traits>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "TableReader.h"
#include "app/ContentHash.h"
#include "sim/RunSummary.h"
#include "app/RunCommand.h"
#include "ModelLoader.h"
#include "params/ParamRegistry.h"
#include "params/ScenarioOptions.h"
#include "sim/Simulation.h"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace crawlsim {
namespace {

// One axis value: a number, a string (e.g. the hand) or a boolean (an on/off parameter).
struct AxisValue {
  enum class Kind { Number, Text, Boolean };
  Kind kind = Kind::Number;
  double number = 0;  // a boolean's too, as 0/1 (the live values a baseline is keyed by)
  bool flag = false;
  std::string text;
  bool isNumber() const { return kind == Kind::Number; }
  ordered_json toJson() const {
    return kind == Kind::Number ? ordered_json(number) : kind == Kind::Boolean ? ordered_json(flag) : ordered_json(text);
  }
  // As the sweep script wrote it, for messages.
  std::string describe() const {
    return kind == Kind::Number ? fmt::format("{:g}", number) : kind == Kind::Boolean ? (flag ? "true" : "false") : "\"" + text + "\"";
  }
};

struct Axis {
  std::string name;
  std::vector<AxisValue> values;
  bool live() const { return name.find('.') != std::string::npos; }  // a live parameter, else setup's
};

struct SweepSpec {
  std::string name;
  std::string base;     // base scenario, resolved path
  double duration = 0;  // 0: the base scenario's
  std::vector<Axis> axes;
  bool has_setup = false;
};

// sweep{} reads its table into the registry; the spec is read from there.
int l_sweep(lua_State* L) {
  luaL_checktype(L, 1, LUA_TTABLE);
  lua_pushvalue(L, 1);
  lua_setfield(L, LUA_REGISTRYINDEX, "crawlsim.sweep");
  return 0;
}

// range(a, b, step) -> {a, a+step, ..., b}; samples(n, lo, hi) -> n seeded uniform values.
int l_range(lua_State* L) {
  const double a = luaL_checknumber(L, 1), b = luaL_checknumber(L, 2), step = luaL_checknumber(L, 3);
  if (!(step > 0) || !(b >= a) || (b - a) / step > 1e6) return luaL_error(L, "range(a, b, step): need a <= b, step > 0");
  lua_newtable(L);
  const long n = std::lround(std::floor((b - a) / step + 1e-9));
  for (long i = 0; i <= n; ++i) {
    lua_pushnumber(L, std::round((a + static_cast<double>(i) * step) * 1e9) / 1e9);
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}

int l_samples(lua_State* L) {
  const lua_Integer n = luaL_checkinteger(L, 1);
  const double lo = luaL_checknumber(L, 2), hi = luaL_checknumber(L, 3);
  if (n < 1 || n > 100000 || !(hi >= lo)) return luaL_error(L, "samples(n, lo, hi): need 1 <= n <= 100000, lo <= hi");
  lua_newtable(L);
  lua_getglobal(L, "math");
  lua_getfield(L, -1, "random");
  for (lua_Integer i = 1; i <= n; ++i) {
    lua_pushvalue(L, -1);
    lua_call(L, 0, 1);
    const double u = lua_tonumber(L, -1);
    lua_pop(L, 1);
    lua_pushnumber(L, lo + u * (hi - lo));
    lua_rawseti(L, -4, i);
  }
  lua_pop(L, 2);
  return 1;
}

void installSweepGlobals(lua_State* L) {
  lua_register(L, "sweep", l_sweep);
  lua_register(L, "range", l_range);
  lua_register(L, "samples", l_samples);
}

SweepSpec readSweepSpec(LuaSandbox& lua, const std::string& file) {
  lua_State* L = lua.get();
  lua_getfield(L, LUA_REGISTRYINDEX, "crawlsim.sweep");
  if (!lua_istable(L, -1)) throw LuaError(file + ": the sweep file must call sweep{ ... }");
  SweepSpec s;
  TableReader t(L, -1, file + ": sweep{}");
  s.name = t.string("name", fs::path(file).stem().string());
  const std::string base = t.string("base", "");
  if (base.empty()) t.fail("base", "is missing (the base scenario file)");
  s.base = (fs::path(file).parent_path() / base).lexically_normal().string();
  s.duration = t.number("duration", 0.0);
  const double maxDuration = scenarioOption("duration").max;  // 0: the base scenario's
  if (s.duration < 0 || s.duration > maxDuration) t.fail("duration", fmt::format("must be in [0, {}] s", maxDuration));
  lua_getfield(L, -1, "setup");
  if (!lua_isnil(L, -1) && !lua_isfunction(L, -1)) t.fail("setup", "must be a function(point)");
  s.has_setup = lua_isfunction(L, -1);
  lua_pop(L, 1);
  t.has("setup");
  t.string("description", "");
  {
    TableReader axes = t.sub("axes");
    lua_Integer n = luaL_len(L, -1);
    if (n < 1) axes.fail("axes", "must list at least one axis");
    for (lua_Integer i = 1; i <= n; ++i) {
      lua_rawgeti(L, -1, i);
      TableReader a(L, -1, file + ": sweep{}", "axes[" + std::to_string(i) + "]");
      Axis axis;
      axis.name = a.string("name", "");
      if (axis.name.empty()) a.fail("name", "is missing");
      TableReader v = a.sub("values");
      const lua_Integer m = luaL_len(L, -1);
      if (m < 1) v.fail("values", "must hold at least one value");
      for (lua_Integer k = 1; k <= m; ++k) {
        lua_rawgeti(L, -1, k);
        AxisValue av;
        if (lua_type(L, -1) == LUA_TNUMBER) {
          av.number = lua_tonumber(L, -1);
          if (!std::isfinite(av.number)) v.fail(std::to_string(k).c_str(), "must be finite");
        } else if (lua_type(L, -1) == LUA_TSTRING) {
          av.kind = AxisValue::Kind::Text;
          av.text = lua_tostring(L, -1);
        } else if (lua_type(L, -1) == LUA_TBOOLEAN) {
          av.kind = AxisValue::Kind::Boolean;
          av.flag = lua_toboolean(L, -1);
          av.number = av.flag ? 1 : 0;
        } else {
          v.fail(std::to_string(k).c_str(), "must be a number, a string or a boolean");
        }
        lua_pop(L, 1);
        axis.values.push_back(av);
      }
      lua_pop(L, 1);  // values
      a.rejectUnknown();
      lua_pop(L, 1);  // axis
      s.axes.push_back(axis);
    }
    lua_pop(L, 1);  // axes
  }
  t.rejectUnknown();
  lua_settop(L, 0);
  return s;
}

// Point index -> one value per axis (the last axis varies fastest).
std::vector<AxisValue> pointValues(const SweepSpec& s, long index) {
  std::vector<AxisValue> v(s.axes.size());
  for (long a = static_cast<long>(s.axes.size()) - 1; a >= 0; --a) {
    const long n = static_cast<long>(s.axes[a].values.size());
    v[a] = s.axes[a].values[index % n];
    index /= n;
  }
  return v;
}

long pointCount(const SweepSpec& s) {
  long n = 1;
  for (const auto& a : s.axes) n *= static_cast<long>(a.values.size());
  return n;
}

// The output columns a point record writes; an axis may not take one of these names.
const std::vector<std::string>& recordColumns() {
  static const std::vector<std::string> cols = {
      "index",          "reached",          "used_hand",      "error_m",         "fell",           "fall_time_s",
      "unsafe_skips",   "speed_before_mps", "speed_after_mps", "speed_after_plain_mps", "recovery_ratio",
      "recovery_time_s", "distance_m",      "error",          "reason",          "key"};
  return cols;
}

// Every axis reaches something, and every value is valid, before anything runs: a dotted
// name is a live parameter of the registry and each value within its range; any other
// name is read by setup(point), so there must be one (whether it reads it is checked on
// each point before its run, see checkSetupReads).
void validateAxes(const SweepSpec& s, const std::string& file) {
  std::vector<std::string> allParams;
  for (const auto& p : paramRegistry()) allParams.push_back(p.fullName());
  for (std::size_t a = 0; a < s.axes.size(); ++a) {
    const Axis& axis = s.axes[a];
    const std::string where = fmt::format("{}: sweep{{}} axes[{}] '{}'", file, a + 1, axis.name);
    for (std::size_t b = 0; b < a; ++b)
      if (s.axes[b].name == axis.name) throw LuaError(where + ": declared twice (also axes[" + std::to_string(b + 1) + "])");
    const auto& cols = recordColumns();
    if (std::find(cols.begin(), cols.end(), axis.name) != cols.end())
      throw LuaError(where + ": the name of an output column of results.csv; rename the axis");
    if (!axis.live()) {
      if (!s.has_setup)
        throw LuaError(where + ": reaches nothing: it has no dot (so it is no live parameter such as cpg.mu) and the " +
                       "sweep has no setup(point) function to read it");
      continue;
    }
    const auto dot = axis.name.find('.');
    const ParamSpec* spec = findParam(std::string_view(axis.name).substr(0, dot), std::string_view(axis.name).substr(dot + 1));
    if (spec == nullptr) {
      const std::string hint = nearestName(axis.name, allParams);
      throw LuaError(where + ": no live parameter of that name" +
                     (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)") + "; `crawlsim repl` then params() lists them");
    }
    for (std::size_t k = 0; k < axis.values.size(); ++k) {
      const AxisValue& v = axis.values[k];
      if (v.kind == AxisValue::Kind::Text)
        throw LuaError(fmt::format("{}: value {} (\"{}\") must be a {}", where, k + 1, v.text, spec->typeName()));
      // The kind and range only: relations between axes are checked on each point's combination.
      const std::string why = v.kind == AxisValue::Kind::Boolean ? checkParamValue(*spec, v.flag) : checkParamValue(*spec, v.number);
      if (!why.empty()) throw LuaError(fmt::format("{}: value {} ({}): {}", where, k + 1, v.describe(), why));
    }
  }
}

// The live-parameter values of a point: its baseline is the plain crawl with exactly these.
std::vector<double> liveValues(const SweepSpec& s, const std::vector<AxisValue>& values) {
  std::vector<double> v;
  for (std::size_t a = 0; a < s.axes.size(); ++a)
    if (s.axes[a].live()) v.push_back(values[a].number);
  return v;
}

// What a point's result depends on besides its axis values: the bytes of the sweep script,
// the base scenario, every file of its lib/ folder and the model, and the binary. Paths are
// not part of the key (a shard run from another directory is the same sweep).
struct SweepInputs {
  ordered_json parts;  // role -> { path, sha256 } or a value, written to the manifest
  std::string key;     // sha256 over the roles and their digests
};

SweepInputs calcInputs(const std::string& sweepFile, const SweepSpec& spec, const std::string& modelPath) {
  SweepInputs in;
  std::string material = "crawlsim sweep inputs 1\n";
  auto file = [&](const std::string& role, const fs::path& path) {
    const std::string h = sha256File(path.string());
    if (h.empty()) throw LuaError(path.string() + ": cannot be read (an input of the sweep)");
    in.parts[role] = {{"path", path.string()}, {"sha256", h}};
    material += role + " " + h + "\n";
  };
  auto value = [&](const std::string& role, const std::string& v) {
    in.parts[role] = v;
    material += role + " " + v + "\n";
  };
  file("sweep", sweepFile);
  file("base", spec.base);
  const fs::path lib = fs::path(scenarioDir(spec.base)) / "lib";
  std::vector<fs::path> libFiles;
  if (fs::is_directory(lib))
    for (const auto& e : fs::recursive_directory_iterator(lib))
      if (e.is_regular_file()) libFiles.push_back(e.path());
  std::sort(libFiles.begin(), libFiles.end());
  for (const auto& f : libFiles) file("lib/" + fs::relative(f, lib).generic_string(), f);
  file("model", modelPath);
  // The files the model reads besides its own (its base, its URDF): a change in one is a
  // change of the model.
  const RobotModel robot = loadRobotModel(modelPath);
  for (std::size_t i = 1; i < robot.input_files.size(); ++i) file("model_input_" + std::to_string(i), robot.input_files[i]);
  value("crawlsim", CRAWLSIM_VERSION);
  value("simbody", CRAWLSIM_SIMBODY_BUILD);
  const std::string exe = sha256File("/proc/self/exe");
  if (exe.empty()) throw LuaError("cannot read /proc/self/exe to key the sweep's results by the binary");
  value("binary_sha256", exe);
  in.key = sha256Hex(material);
  return in;
}

std::string canonicalValue(const ordered_json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return v.is_string() ? "\"" + v.get<std::string>() + "\"" : fmt::format("{:.17g}", v.get<double>());
}

// A point's key: the sweep's inputs, its index and its axis values (as stored in its json,
// so sweep-merge can check it without the sweep script).
std::string pointKey(const std::string& inputsKey, const std::vector<std::string>& axisNames, long index,
                     const ordered_json& rec) {
  std::string material = "crawlsim sweep point 1\n" + inputsKey + "\n" + std::to_string(index) + "\n";
  for (const auto& name : axisNames) {
    if (!rec.contains(name) || !(rec[name].is_number() || rec[name].is_string() || rec[name].is_boolean())) return "";
    material += name + "=" + canonicalValue(rec[name]) + "\n";
  }
  return sha256Hex(material);
}

std::vector<std::string> axisNames(const SweepSpec& s) {
  std::vector<std::string> n;
  for (const auto& a : s.axes) n.push_back(a.name);
  return n;
}

ordered_json axisRecord(const SweepSpec& s, long index) {
  ordered_json rec;
  rec["index"] = index;
  const auto values = pointValues(s, index);
  for (std::size_t a = 0; a < s.axes.size(); ++a) rec[s.axes[a].name] = values[a].toJson();
  return rec;
}

struct Baseline {
  std::vector<Touchdown> touchdowns;
  std::vector<std::pair<double, double>> travel;  // (t, distance) every 10 ms
};

// __index/__pairs of the point table setup(point) gets: they note which axes it reads.
int l_pointIndex(lua_State* L) {
  lua_pushvalue(L, 2);
  lua_pushboolean(L, 1);
  lua_settable(L, lua_upvalueindex(2));
  lua_pushvalue(L, 2);
  lua_gettable(L, lua_upvalueindex(1));
  return 1;
}
int l_pointNewIndex(lua_State* L) {
  lua_settop(L, 3);
  lua_rawset(L, lua_upvalueindex(1));
  return 0;
}
int l_valuesNext(lua_State* L) {
  luaL_checktype(L, 1, LUA_TTABLE);
  lua_settop(L, 2);
  if (lua_next(L, 1)) return 2;
  lua_pushnil(L);
  return 1;
}
int l_pointPairs(lua_State* L) {
  lua_pushnil(L);
  while (lua_next(L, lua_upvalueindex(1))) {
    lua_pop(L, 1);
    lua_pushvalue(L, -1);
    lua_pushboolean(L, 1);
    lua_settable(L, lua_upvalueindex(2));
  }
  lua_pushcfunction(L, l_valuesNext);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_pushnil(L);
  return 3;
}

// Pushes the point proxy over the table at the top (which it pops); reads go to `reads`.
void pushPointProxy(lua_State* L, int reads) {
  const int values = lua_gettop(L);
  lua_newtable(L);  // the proxy
  lua_newtable(L);  // its metatable
  const std::pair<const char*, lua_CFunction> metas[] = {{"__index", l_pointIndex}, {"__newindex", l_pointNewIndex},
                                                          {"__pairs", l_pointPairs}};
  for (const auto& [name, fn] : metas) {
    lua_pushvalue(L, values);
    lua_pushvalue(L, reads);
    lua_pushcclosure(L, fn, 2);
    lua_setfield(L, -2, name);
  }
  lua_setmetatable(L, -2);
  lua_remove(L, values);
}

enum class PointMode {
  kBaseline,   // the plain crawl with the point's live parameters, no marks, no setup
  kSetupOnly,  // everything up to the run (axes, setup): validates the point, runs nothing
  kFull,
};

// What a point's run is made of once its setup ran: a run whose scripting layer is inert
// (no at()/every() timer, no on() handler, no rule replaced by Lua) never enters Lua while
// it runs, so it is a function of these alone (the sweep runs no logs, and expectations are
// not part of its record).
struct PointSetup {
  std::vector<Mark> marks;  // the marks in the run from t = 0, in order
  std::vector<Mark> timed;  // mark{ from = t }: enter the run at timed_from
  std::vector<double> timed_from;
  ControllerParams params;
  ScenarioConfig config;
  std::string not_inert;    // empty: inert; else what runs Lua during the run
};

struct PointRun {
  ordered_json record;
  Baseline baseline;                 // kBaseline
  std::vector<std::string> unread;  // kSetupOnly: setup axes setup(point) did not read
  PointSetup setup;                  // kSetupOnly
};

PointSetup describeSetup(ScenarioSession& session) {
  PointSetup s;
  ScenarioApi& api = session.api();
  s.marks = api.pendingMarks();
  s.timed = api.getRunState().timed_marks;
  s.timed_from = api.getRunState().timed_from;
  s.params = api.params();
  s.config = session.config();
  if (api.hasTimers()) s.not_inert = "an at() or every() timer";
  else if (api.hasHandlers()) s.not_inert = "an on() handler";
  for (int r = 0; r < ScenarioApi::kNumRules && s.not_inert.empty(); ++r)
    if (api.ruleRef(r) != LUA_NOREF) s.not_inert = std::string("rules.") + ScenarioApi::ruleNames()[r];
  return s;
}

// Opens the base scenario with the sweep's point applied: its live parameters and, unless
// kBaseline, its setup(point). Throws LuaError.
void openPoint(ScenarioSession& session, const std::string& sweepFile, const SweepSpec& spec, long index,
               PointMode mode, const Baseline* baseline, PointRun& out) {
  LuaSandbox& lua = session.lua();
  installSweepGlobals(lua.get());
  lua_State* L = lua.get();
  lua.runFile(sweepFile, 0);  // defines sweep{} (and helpers) in this point's state
  lua_settop(L, 0);
  const auto values = pointValues(spec, index);
  ordered_json& rec = out.record;
  rec = axisRecord(spec, index);
  const bool recordBaseline = mode == PointMode::kBaseline;
  OpenOptions open;
  if (spec.duration > 0) open.duration = spec.duration;
  open.start_simulation = mode != PointMode::kSetupOnly;
  open.before_start = [&](ScenarioSession& opened) {
    // Dotted axis names are live parameters: "cpg.mu" = 0.25 (the baseline's too). Their
    // ranges were checked (validateAxes); the relations between them (a reach window's
    // start <= its end) hold for the point's values together, whatever the axes' order.
    ControllerParams& params = opened.api().params();
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      if (!spec.axes[a].live()) continue;
      const auto dot = spec.axes[a].name.find('.');
      const std::string_view name(spec.axes[a].name);
      const ParamSpec* p = findParam(name.substr(0, dot), name.substr(dot + 1));
      if (p->isBoolean()) p->flag(params) = values[a].flag;
      else p->ref(params) = values[a].number;
    }
    const std::string broken = checkParamRelations(params);
    if (!broken.empty()) throw LuaError(broken);
    if (recordBaseline) return;
    // The point's table, the baseline's natural landings, then setup.
    lua_newtable(L);
    const int reads = lua_gettop(L);
    lua_newtable(L);
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      if (values[a].kind == AxisValue::Kind::Number) lua_pushnumber(L, values[a].number);
      else if (values[a].kind == AxisValue::Kind::Boolean) lua_pushboolean(L, values[a].flag);
      else lua_pushstring(L, values[a].text.c_str());
      lua_setfield(L, -2, spec.axes[a].name.c_str());
    }
    pushPointProxy(L, reads);
    lua_setglobal(L, "point");
    lua_newtable(L);
    int k = 1;
    for (const auto& td : baseline->touchdowns) {
      lua_createtable(L, 0, 4);
      lua_pushstring(L, td.limb.c_str()), lua_setfield(L, -2, "limb");
      lua_pushnumber(L, td.t), lua_setfield(L, -2, "t");
      lua_pushnumber(L, td.x), lua_setfield(L, -2, "x");
      lua_pushnumber(L, td.y), lua_setfield(L, -2, "y");
      lua_rawseti(L, -2, k++);
    }
    lua_setglobal(L, "baseline_touchdowns");
    lua_getfield(L, LUA_REGISTRYINDEX, "crawlsim.sweep");
    lua_getfield(L, -1, "setup");
    lua_remove(L, -2);
    if (lua_isfunction(L, -1)) {
      lua_getglobal(L, "point");
      lua.protectedCall(1, 0, "sweep setup of point " + std::to_string(index));
    } else {
      lua_pop(L, 1);
    }
    if (mode == PointMode::kSetupOnly) {
      for (const auto& axis : spec.axes) {
        lua_getfield(L, reads, axis.name.c_str());
        if (!axis.live() && !lua_toboolean(L, -1)) out.unread.push_back(axis.name);
        lua_pop(L, 1);
      }
    }
    lua_settop(L, 0);
  };
  std::string error;
  if (session.open(open, error) != kExitOk) throw LuaError(error);
}

// The outcome columns of a finished point run (rec holds its axis values already).
void recordOutcome(ordered_json& rec, const Simulation& sim, const std::string& error, const Baseline* baseline) {
  const auto& met = sim.metrics();
  const double tRun = sim.getTime();
  const auto& marks = sim.controller().decision().marks();
  const Mark* m = marks.empty() ? nullptr : &marks.front();
  rec["reached"] = m && m->reached;
  rec["used_hand"] = m && m->used_hand ? ordered_json(std::string(handName(*m->used_hand))) : ordered_json(nullptr);
  rec["error_m"] = m && m->error_m ? ordered_json(*m->error_m) : ordered_json(nullptr);
  rec["fell"] = met.fell();
  rec["fall_time_s"] = met.fallTime() ? ordered_json(*met.fallTime()) : ordered_json(nullptr);
  rec["unsafe_skips"] = m ? m->unsafe_skips : 0;  // swings the safety check refused the reach
  // Speed over 3 s before the reach and 5 s after its end; recovery = how much of the
  // plain crawl's travel over those 5 s this run made (1 = no lasting cost). A window
  // that does not fit in the run leaves its columns empty and says why in `error`.
  std::vector<std::string> why;
  const double tReach = m && m->reach_start_s ? *m->reach_start_s : NAN;
  // A reach that touched down but never reached its mark is taken to end this long after
  // the touchdown: the paper's touch time (0.5 s) and 0.1 s more, about when a reached one
  // would have ended with it. decision.touch_time's default is 0.35 s now, so for a default
  // run this is 0.15 s after a reached one's end (left as it is: another value changes the
  // stored sweeps' speed_after columns).
  constexpr double kUnreachedReachEnd = 0.6;  // s
  const double tEnd =
      m && m->reached_s ? *m->reached_s : (m && m->touchdown_s ? *m->touchdown_s + kUnreachedReachEnd : NAN);
  auto fits = [&](double a, double b) { return a >= -1e-9 && b > a && b <= tRun + 1e-9; };
  auto speed = [&](double a, double b) { return fits(a, b) ? met.distanceBetween(a, b) / (b - a) : NAN; };
  const double tPlain = baseline->travel.empty() ? 0.0 : baseline->travel.back().first;
  auto plainSpeed = [&](double a, double b) {
    if (!(b > a && a >= -1e-9 && b <= tPlain + 1e-9)) return static_cast<double>(NAN);
    auto at = [&](double t) {
      for (const auto& p : baseline->travel) if (p.first >= t - 1e-9) return p.second;
      return baseline->travel.back().second;
    };
    return (at(b) - at(a)) / (b - a);
  };
  auto num = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  // s: windows of several gait cycles (~1 s each), so the speed's swing within a cycle
  // averages out; longer after the reach, where the gait settles back.
  constexpr double kBefore = 3.0, kAfter = 5.0;
  if (!m) why.push_back("no mark in the point, so no speed or recovery windows");
  else if (!std::isfinite(tReach)) why.push_back("no reach started, so no speed or recovery windows");
  else if (!fits(tReach - kBefore, tReach))
    why.push_back(fmt::format("speed_before_mps: the {:g} s window before the reach (at {:.3f} s) starts before t = 0",
                              kBefore, tReach));
  if (std::isfinite(tReach) && !std::isfinite(tEnd))
    why.push_back("speed_after_mps, recovery_ratio, recovery_time_s: the hand never touched down on the mark");
  else if (std::isfinite(tEnd) && !fits(tEnd, tEnd + kAfter))
    why.push_back(fmt::format("speed_after_mps, speed_after_plain_mps, recovery_ratio: the {:g} s window after the "
                              "reach's end ({:.3f} s) ends after the run ({:g} s); a longer duration evaluates it",
                              kAfter, tEnd, tRun));
  rec["speed_before_mps"] = num(speed(tReach - kBefore, tReach));
  rec["speed_after_mps"] = num(speed(tEnd, tEnd + kAfter));
  rec["speed_after_plain_mps"] = num(plainSpeed(tEnd, tEnd + kAfter));
  rec["recovery_ratio"] = num(speed(tEnd, tEnd + kAfter) / plainSpeed(tEnd, tEnd + kAfter));
  // Time to recover the gait: from the reach's end until the speed over one gait cycle
  // (1 s window) is back to 95 % of the plain crawl's over the same window. Empty, with
  // the reason, when no window fits, the robot fell or it did not recover within the run.
  double recovery = NAN;
  constexpr double kWindow = 1.0, kEvery = 0.05;  // s: one gait cycle, tried every 50 ms
  // "Recovered": within 5 % of the plain crawl's speed over the same window (README).
  constexpr double kRecovered = 0.95;
  if (std::isfinite(tEnd)) {
    if (met.fell()) {
      why.push_back("recovery_time_s: the robot fell");
    } else if (!fits(tEnd, tEnd + kWindow)) {
      why.push_back(fmt::format("recovery_time_s: no {:g} s window fits between the reach's end ({:.3f} s) and the "
                                "run's end ({:g} s)", kWindow, tEnd, tRun));
    } else {
      for (double t = tEnd; t + kWindow <= tRun + 1e-9; t += kEvery) {
        if (speed(t, t + kWindow) >= kRecovered * plainSpeed(t, t + kWindow)) {
          recovery = t - tEnd;
          break;
        }
      }
      if (!std::isfinite(recovery))
        why.push_back(fmt::format("recovery_time_s: not back to 95 % of the plain crawl's speed by the run's end ({:g} s)", tRun));
    }
  }
  rec["recovery_time_s"] = num(recovery);
  rec["distance_m"] = met.distance();
  if (!error.empty()) why.insert(why.begin(), error);
  std::string all;
  for (const auto& w : why) all += (all.empty() ? "" : "; ") + w;
  rec["error"] = all.empty() ? ordered_json(nullptr) : ordered_json(all);
  // Why the point's mark was not reached (empty when it was): the wording of summary.json's
  // marks[].reason (RunSummary.cpp), the last column so the others keep their places.
  const std::string reason = m ? describeMiss(sim, *m) : std::string();
  rec["reason"] = reason.empty() ? ordered_json(nullptr) : ordered_json(reason);
}

// Runs one scenario (the base, with the sweep's point applied) and returns its record.
PointRun runPoint(const std::string& sweepFile, const SweepSpec& spec, long index, PointMode mode,
                  const Baseline* baseline) {
  PointRun out;
  ScenarioSession session(spec.base);
  openPoint(session, sweepFile, spec, index, mode, baseline, out);
  if (mode == PointMode::kSetupOnly) {
    out.setup = describeSetup(session);
    return out;
  }
  Simulation& sim = session.sim();
  const bool recordBaseline = mode == PointMode::kBaseline;
  if (recordBaseline) sim.controller().decision().marks().clear();  // the baseline crawls without marks
  const RunOutcome outcome = session.runToEnd();
  const std::string error = outcome.error.value_or("");
  const auto& met = sim.metrics();
  if (recordBaseline) {
    if (!error.empty()) throw std::runtime_error(error);
    out.baseline.touchdowns = met.touchdowns();
    for (double t = 0; t <= sim.getTime() + 1e-9; t += 0.01) out.baseline.travel.emplace_back(t, met.distanceBetween(0, t));
    return out;
  }
  recordOutcome(out.record, sim, error, baseline);
  return out;
}

std::string csvCell(const ordered_json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_integer()) return std::to_string(v.get<long>());
  if (v.is_number()) return fmt::format("{:.6g}", v.get<double>());
  std::string s = v.get<std::string>();
  if (s.find_first_of(",\"\n") != std::string::npos) {
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return s;
}

std::string pointFile(long index) { return fmt::format("{:06d}.json", index); }

// Writes through a temporary name unique to this process: a reader never sees half a file.
void writeAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp" + std::to_string(::getpid());
  { std::ofstream(tmp, std::ios::binary) << text; }
  fs::rename(tmp, path);
}

// The points of a folder, by index (the unreadable ones left out, named in `bad`).
std::map<long, ordered_json> readPoints(const fs::path& dir, std::vector<fs::path>* bad) {
  std::map<long, ordered_json> rows;
  if (!fs::is_directory(dir / "points")) return rows;
  for (const auto& e : fs::directory_iterator(dir / "points")) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    ordered_json j = ordered_json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.contains("index") || !j["index"].is_number_integer()) {
      if (bad) bad->push_back(e.path());
      continue;
    }
    rows[j["index"].get<long>()] = j;
  }
  return rows;
}

// results.csv from the given points, sorted by index: identical whatever the number of jobs
// or shards that produced them. The key stays in the points and the manifest.
void writeResults(const fs::path& dir, const std::map<long, ordered_json>& rows) {
  std::ostringstream out;
  if (!rows.empty()) {
    std::vector<std::string> cols;
    for (auto it = rows.begin()->second.begin(); it != rows.begin()->second.end(); ++it)
      if (it.key() != "key") cols.push_back(it.key());
    for (std::size_t i = 0; i < cols.size(); ++i) out << cols[i] << (i + 1 < cols.size() ? "," : "\n");
    for (const auto& [idx, j] : rows) {
      for (std::size_t i = 0; i < cols.size(); ++i)
        out << (j.contains(cols[i]) ? csvCell(j[cols[i]]) : "") << (i + 1 < cols.size() ? "," : "\n");
    }
  }
  writeAtomically(dir / "results.csv", out.str());
}

// OUT/manifest.json: what produced the folder's points, and each point's key.
void writeManifest(const fs::path& dir, const std::string& name, const SweepInputs& in, const std::vector<std::string>& axes,
                   long total, const std::map<long, ordered_json>& rows) {
  ordered_json m;
  m["sweep"] = name;
  m["inputs_key"] = in.key;
  m["inputs"] = in.parts;
  m["axes"] = axes;
  m["points_total"] = total;
  ordered_json keys = ordered_json::object();
  for (const auto& [idx, j] : rows) keys[pointFile(idx)] = j.value("key", "");
  m["points"] = keys;
  writeAtomically(dir / "manifest.json", m.dump(1) + "\n");
}

ordered_json readManifest(const fs::path& dir) {
  std::ifstream in(dir / "manifest.json");
  if (!in) return nullptr;
  ordered_json m = ordered_json::parse(in, nullptr, false);
  return m.is_discarded() || !m.is_object() ? ordered_json(nullptr) : m;
}

// Which inputs differ between an old manifest and this sweep, for the message.
std::string changedInputs(const ordered_json& old, const SweepInputs& in, const std::vector<std::string>& axes) {
  if (old.is_null()) return "the folder has no readable manifest.json";
  std::vector<std::string> changed;
  auto digest = [](const ordered_json& v) {
    return v.is_object() ? v.value("sha256", std::string()) : v.is_string() ? v.get<std::string>() : std::string();
  };
  const ordered_json oldParts = old.value("inputs", ordered_json::object());
  for (auto it = in.parts.begin(); it != in.parts.end(); ++it)
    if (!oldParts.contains(it.key()) || digest(oldParts[it.key()]) != digest(it.value())) changed.push_back(it.key());
  for (auto it = oldParts.begin(); it != oldParts.end(); ++it)
    if (!in.parts.contains(it.key())) changed.push_back(it.key() + " (gone)");
  if (old.value("axes", ordered_json::array()) != ordered_json(axes)) changed.push_back("axes");
  if (changed.empty()) return "the axis values";
  std::string s;
  for (const auto& c : changed) s += (s.empty() ? "" : ", ") + c;
  return s;
}

// Runs fn(0..n-1) on `jobs` threads; fn catches its own exceptions.
// Ctrl-C during a sweep: the workers take no new point, the run stops at once (finished
// points are whole files: written to .tmp, then renamed) and says how to resume.
std::atomic<bool> g_sweepInterrupted{false};  // lock-free: set by the handler, read by the workers
void onSweepSigint(int) { g_sweepInterrupted = true; }
std::function<void()> g_onSweepInterrupt;

std::string shellWord(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+") == std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The command that carries on with the same sweep, folder, jobs and shard.
std::string resumeCommand(const SweepRequest& req) {
  std::error_code ec;
  const std::string self = fs::read_symlink("/proc/self/exe", ec).string();
  std::string cmd = shellWord(ec ? std::string("crawlsim") : self) + " sweep " + shellWord(req.sweep_file) + " --out " +
                    shellWord(req.out_dir);
  if (req.jobs > 0) cmd += " --jobs " + std::to_string(req.jobs);
  if (req.shard_count > 1) cmd += fmt::format(" --shard {}/{}", req.shard_index, req.shard_count);
  if (req.quiet) cmd += " --quiet";
  return cmd;
}

// Runs fn(0), ..., fn(n - 1) on `jobs` threads.
template <class Fn>
void parallelFor(std::size_t n, int jobs, Fn fn) {
  std::atomic<std::size_t> next{0};
  const int threads = std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, n)));
  std::atomic<int> running{threads};
  auto worker = [&] {
    for (std::size_t k; !g_sweepInterrupted && (k = next++) < n;) fn(k);
    --running;
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < threads; ++j) pool.emplace_back(worker);
  while (running > 0 && !g_sweepInterrupted) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (g_sweepInterrupted) g_onSweepInterrupt();  // does not return: the points still running are dropped
  for (auto& th : pool) th.join();
}

// parallelFor with fn(k, worker): worker is the thread's number, for state a thread keeps
// between its k (each thread takes the next k, so a thread's k increase).
template <class Fn>
void parallelForWorkers(std::size_t n, int jobs, Fn fn) {
  std::atomic<int> nextWorker{0};
  const int threads = std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, n)));
  std::vector<std::atomic<int>> ids(static_cast<std::size_t>(threads));
  for (auto& id : ids) id = -1;
  parallelFor(n, jobs, [&](std::size_t k) {
    thread_local std::vector<std::atomic<int>>* owner = nullptr;
    thread_local int mine = -1;
    if (owner != &ids) owner = &ids, mine = nextWorker++;
    fn(k, mine);
  });
}

// --- Sweeps that share work (issue 14, part 4) ---------------------------------------
// A group's prefix: the base scenario with the group's live-parameter values, without
// setup(point). A point of the group whose setup only laid marks that enter the run later
// (mark{ from = t }), whose run is inert (PointSetup: Lua never runs in it) and whose
// parameters and scenario{} are the prefix's, runs exactly as the prefix until the step at
// which its first mark enters: before it the marks are not in the run at all. So it goes
// on from the prefix's state at that step, its marks added there as its own run adds them.
struct Branch {
  std::size_t group = 0;    // index into the groups
  bool branched = false;
  std::vector<Mark> extra;  // its timed marks, in order
  std::vector<double> extra_from;
  double first_from = INFINITY;  // the earliest: the prefix is shared up to it
};

struct PrefixGroup {
  long rep = 0;               // a point with the group's live values (its baseline's)
  PointSetup prefix;          // the prefix as opened
  std::vector<long> members;  // indices into todo of its branchable points
};

// Why a point cannot branch from its group's prefix; empty when it can.
std::string branchBlocker(const PointSetup& point, const PointSetup& prefix) {
  if (!prefix.not_inert.empty()) return "the base scenario's run calls Lua (" + prefix.not_inert + ")";
  if (!point.not_inert.empty()) return "its run calls Lua (" + point.not_inert + ")";
  if (!prefix.timed.empty()) return "the base scenario lays marks with from =";
  if (!sameParams(point.params, prefix.params)) return "its setup changed a parameter";
  const ScenarioConfig& a = point.config;
  const ScenarioConfig& b = prefix.config;
  if (a.duration != b.duration || a.step != b.step || a.integrator != b.integrator || a.seed != b.seed || a.model != b.model ||
      a.log_dt != b.log_dt)
    return "its setup changed scenario{}";
  bool same = point.marks.size() == prefix.marks.size();
  for (std::size_t i = 0; same && i < prefix.marks.size(); ++i) {
    const Mark& m = point.marks[i];
    const Mark& n = prefix.marks[i];
    same = m.id == n.id && m.x == n.x && m.y == n.y && m.radius == n.radius && m.hand == n.hand;
  }
  if (!same) return "its setup lays marks from t = 0 (mark{ from = t } lets the run before t be shared)";
  return "";
}

// Opens a group's prefix, started (the runner's onStart done, as runToEnd would).
std::unique_ptr<ScenarioSession> openPrefix(const std::string& sweepFile, const SweepSpec& spec, long rep,
                                            const Baseline* baseline) {
  auto session = std::make_unique<ScenarioSession>(spec.base);
  PointRun scratch;
  openPoint(*session, sweepFile, spec, rep, PointMode::kBaseline, baseline, scratch);
  session->runner().start();
  return session;
}

}  // namespace

int runSweep(const SweepRequest& req) {
  if (!fs::exists(req.sweep_file)) {
    std::cerr << "crawlsim: " << req.sweep_file << ": no such sweep file\n";
    return kExitBadInput;
  }
  if (req.shard_count < 1 || req.shard_index < 1 || req.shard_index > req.shard_count) {
    std::cerr << "crawlsim: --shard I/N needs 1 <= I <= N\n";
    return kExitBadInput;
  }
  SweepSpec spec;
  SweepInputs inputs;
  try {
    ControllerParams params;
    LuaSandbox lua({}, 1);
    installSweepGlobals(lua.get());
    ScenarioApi api(lua, params);  // the scenario API exists (setup functions may use it)
    lua.runFile(req.sweep_file, 0);
    spec = readSweepSpec(lua, req.sweep_file);
    if (!fs::exists(spec.base)) throw LuaError(req.sweep_file + ": base scenario " + spec.base + " not found");
    validateAxes(spec, req.sweep_file);
    ScenarioSession base(spec.base);
    OpenOptions loadOnly;
    loadOnly.start_simulation = false;
    std::string error;
    if (base.open(loadOnly, error) != kExitOk) throw LuaError(error);
    inputs = calcInputs(req.sweep_file, spec, resolveModelPath(base.config().model, spec.base));
  } catch (const std::exception& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
    return kExitBadInput;
  }
  const fs::path out(req.out_dir);
  fs::create_directories(out / "points");
  const long total = pointCount(spec);
  const auto names = axisNames(spec);
  auto expectedKey = [&](long i) { return pointKey(inputs.key, names, i, axisRecord(spec, i)); };
  // A stored point is reused only if its key says this very sweep produced it; any other
  // (changed script, scenario, lib, model, binary or axes) is removed and rerun.
  std::vector<fs::path> unreadable;
  std::map<long, ordered_json> kept;
  long stale = 0;
  for (auto& [idx, j] : readPoints(out, &unreadable)) {
    if (idx >= 0 && idx < total && j.value("key", std::string()) == expectedKey(idx)) {
      kept[idx] = std::move(j);
    } else {
      fs::remove(out / "points" / pointFile(idx));
      ++stale;
    }
  }
  for (const auto& p : unreadable) fs::remove(p), ++stale;
  if (stale > 0)
    std::cerr << fmt::format("crawlsim: {}: {} stored point(s) were made by a different sweep (changed: {}); removed, "
                             "this shard reruns its own\n",
                             out.string(), stale, changedInputs(readManifest(out), inputs, names));
  std::vector<long> todo;
  long done = 0, mine = 0;
  for (long i = 0; i < total; ++i) {
    if (i % req.shard_count != req.shard_index - 1) continue;
    ++mine;
    if (kept.count(i)) ++done;  // resume
    else todo.push_back(i);
  }
  std::atomic<long> finished{0}, windowNotes{0};
  const bool bar = !req.quiet && isatty(STDERR_FILENO);
  g_sweepInterrupted = false;
  g_onSweepInterrupt = [&] {
    if (bar) std::fprintf(stderr, "\n");
    std::cerr << fmt::format("crawlsim: sweep interrupted: {} of {} points of this shard done ({} in this run), kept in {}\n"
                             "crawlsim: resume with: {}\n",
                             done + finished.load(), mine, finished.load(), (out / "points").string(), resumeCommand(req));
    std::cerr.flush();
    std::cout.flush();
    std::_Exit(kExitInterrupted);
  };
  const auto previousSigint = std::signal(SIGINT, onSweepSigint);
  const int jobs = req.jobs > 0 ? req.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::mutex ioMutex;
  std::string firstError;
  auto fail = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(ioMutex);
    if (firstError.empty()) firstError = what;
  };
  // One baseline per combination of live-parameter values among the points to run: the
  // natural landings of cpg.mu = 0.22 are mu = 0.22's own.
  std::map<std::vector<double>, Baseline> baselines;
  std::vector<long> baselineOf;  // a representative point of each combination
  for (long i : todo) {
    const auto live = liveValues(spec, pointValues(spec, i));
    if (baselines.emplace(live, Baseline{}).second) baselineOf.push_back(i);
  }
  parallelFor(baselineOf.size(), jobs, [&](std::size_t k) {
    const long i = baselineOf[k];
    try {
      Baseline b = runPoint(req.sweep_file, spec, i, PointMode::kBaseline, nullptr).baseline;
      std::lock_guard<std::mutex> lock(ioMutex);
      baselines[liveValues(spec, pointValues(spec, i))] = std::move(b);
    } catch (const std::exception& e) {
      fail(fmt::format("baseline run of {} (live parameters of point {}) failed: {}", spec.base, i, e.what()));
    }
  });
  if (!firstError.empty()) {
    std::cerr << "crawlsim: " << firstError << "\n";
    return kExitBadInput;
  }
  auto baselineFor = [&](long i) { return &baselines.at(liveValues(spec, pointValues(spec, i))); };
  // Every point's setup runs once before any point does: a bad mark or an axis setup never
  // reads stops the sweep before its first run.
  std::map<std::string, long> readBy;  // setup axis -> points whose setup read it
  for (const auto& a : spec.axes)
    if (!a.live()) readBy[a.name] = 0;
  std::vector<PointSetup> setups(todo.size());
  parallelFor(todo.size(), jobs, [&](std::size_t k) {
    try {
      PointRun dry = runPoint(req.sweep_file, spec, todo[k], PointMode::kSetupOnly, baselineFor(todo[k]));
      const auto& unread = dry.unread;
      setups[k] = std::move(dry.setup);
      std::lock_guard<std::mutex> lock(ioMutex);
      for (auto& [name, n] : readBy)
        if (std::find(unread.begin(), unread.end(), name) == unread.end()) ++n;
    } catch (const std::exception& e) {
      fail(fmt::format("point {}: {}", todo[k], e.what()));
    }
  });
  for (const auto& [name, n] : readBy)
    if (n == 0 && !todo.empty() && firstError.empty())
      firstError = fmt::format("{}: sweep{{}} axis '{}' reaches nothing: setup(point) never reads point.{} (so "
                               "every value would give the same run)",
                               req.sweep_file, name, name);
  if (!firstError.empty()) {
    std::cerr << "crawlsim: " << firstError << " (nothing was run)\n";
    writeResults(out, kept);
    writeManifest(out, spec.name, inputs, names, total, kept);
    return kExitBadInput;
  }
  // Shared prefixes: per live-parameter combination, the points that may branch from it.
  // Each thread that runs points of a group runs its prefix once, so a group of fewer
  // than jobs + 2 points gains nothing and runs from t = 0.
  std::vector<Branch> branches(todo.size());
  std::vector<PrefixGroup> groups;
  std::map<std::string, long> blockers;  // why points did not branch -> how many
  if (req.branch && !todo.empty()) {
    std::map<std::vector<double>, std::size_t> groupOf;
    for (std::size_t k = 0; k < todo.size(); ++k) {
      const auto live = liveValues(spec, pointValues(spec, todo[k]));
      auto [it, added] = groupOf.emplace(live, groups.size());
      if (added) groups.push_back(PrefixGroup{todo[k], {}, {}});
      branches[k].group = it->second;
    }
    parallelFor(groups.size(), jobs, [&](std::size_t gi) {  // each prefix as opened, for the comparison
      try {
        auto session = openPrefix(req.sweep_file, spec, groups[gi].rep, baselineFor(groups[gi].rep));
        groups[gi].prefix = describeSetup(*session);
      } catch (const std::exception& e) {
        groups[gi].prefix.not_inert = std::string("its prefix did not open: ") + e.what();
      }
    });
    for (std::size_t k = 0; k < todo.size(); ++k) {
      PrefixGroup& g = groups[branches[k].group];
      const std::string why = branchBlocker(setups[k], g.prefix);
      if (!why.empty()) {
        ++blockers[why];
        continue;
      }
      Branch& b = branches[k];
      b.extra = setups[k].timed;
      b.extra_from = setups[k].timed_from;
      for (double f : b.extra_from) b.first_from = std::min(b.first_from, f);
      g.members.push_back(static_cast<long>(k));
    }
    for (auto& g : groups) {
      if (static_cast<long>(g.members.size()) < jobs + 2) {
        if (!g.members.empty()) blockers["fewer points share its prefix than --jobs + 2"] += static_cast<long>(g.members.size());
        g.members.clear();
      }
      for (long k : g.members) branches[static_cast<std::size_t>(k)].branched = true;
    }
  }
  // Branched points by group and branch time (a thread's prefix only moves forward), then
  // the others.
  std::vector<std::size_t> order(todo.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Branch& x = branches[a];
    const Branch& y = branches[b];
    if (x.branched != y.branched) return x.branched;
    if (!x.branched) return false;
    return x.group != y.group ? x.group < y.group : x.first_from < y.first_from;
  });
  long branched = 0;
  double firstBranch = INFINITY, lastBranch = 0;
  for (const auto& b : branches) {
    if (!b.branched) continue;
    ++branched;
    const double t = std::min(b.first_from, spec.duration > 0 ? spec.duration : b.first_from);
    firstBranch = std::min(firstBranch, t);
    lastBranch = std::max(lastBranch, t);
  }
  struct Worker {
    std::unique_ptr<ScenarioSession> session;
    std::size_t group = 0;
    double before = -INFINITY;  // the session's time one step before now (-inf at t = 0)
  };
  // One worker thread forks: a fork() taken while another thread of this process holds a
  // lock (the allocator's) leaves that lock held forever in the copy. Under ASan a
  // branched sweep with two workers hung in the copy's first allocation (measured).
  const int branchJobs = 1;
  std::vector<Worker> workers(static_cast<std::size_t>(branchJobs));
  // A branched point: its thread's prefix of the group moved on to the step at which the
  // point's first mark enters (the same test as ScenarioApi::enterDueMarks); then a fork
  // of this process lays the point's marks there through the API (due ones enter, later
  // ones wait), runs the rest and sends back the record, while the prefix stays as it was
  // for the thread's next point. A forked copy is the prefix's state bit for bit; putting
  // a saved state back re-initializes the integrator, which is not (it moved one point's
  // speed in the 5th digit).
  auto runBranched = [&](std::size_t k, int w) {
    const long idx = todo[k];
    const Branch& b = branches[k];
    Worker& W = workers[static_cast<std::size_t>(w)];
    // The session is at this point's branch step or before it unless one step ago the
    // point's first mark would already have entered.
    if (!W.session || W.group != b.group || !(W.before + 1e-9 < b.first_from)) {
      W.session.reset();
      W.session = openPrefix(req.sweep_file, spec, groups[b.group].rep, baselineFor(idx));
      W.group = b.group;
      W.before = -INFINITY;
    }
    ScenarioSession& S = *W.session;
    Simulation& sim = S.sim();
    const long last = std::lround(S.config().duration / sim.getStepSize());
    while (sim.getStepCount() < last && sim.getTime() + 1e-9 < b.first_from) {
      W.before = sim.getTime();
      S.runner().step();
    }
    for (const Mark& m : b.extra)
      if (sim.controller().decision().findMark(m.id) >= 0)
        throw std::runtime_error("mark id '" + m.id + "' of the point is also the base's");
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe() failed");
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]), ::close(fds[1]);
      throw std::runtime_error("fork() failed");
    }
    if (pid == 0) {  // the copy: only this thread, no Lua, no locks of the others taken
      ::close(fds[0]);
      std::string text;
      try {
        for (std::size_t i = 0; i < b.extra.size(); ++i) S.api().addMark(b.extra[i], b.extra_from[i]);
        const RunOutcome outcome = S.continueToEnd();
        ordered_json rec = axisRecord(spec, idx);
        recordOutcome(rec, sim, outcome.error.value_or(""), baselineFor(idx));
        text = rec.dump();
      } catch (const std::exception& e) {
        text = std::string("!") + e.what();
      }
      for (std::size_t off = 0; off < text.size();) {
        const ssize_t n = ::write(fds[1], text.data() + off, text.size() - off);
        if (n <= 0) ::_exit(3);
        off += static_cast<std::size_t>(n);
      }
      ::_exit(0);
    }
    ::close(fds[1]);
    std::string text;
    char buf[4096];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
      if (n < 0) {
        if (errno == EINTR) continue;
        break;
      }
      text.append(buf, static_cast<std::size_t>(n));
    }
    ::close(fds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || text.empty())
      throw std::runtime_error("the branched run of the point ended abnormally");
    if (text[0] == '!') throw std::runtime_error(text.substr(1));
    return ordered_json::parse(text);
  };
  const auto t0 = std::chrono::steady_clock::now();
  parallelForWorkers(todo.size(), branchJobs, [&](std::size_t o, int w) {
    const std::size_t k = order[o];
    const long idx = todo[k];
    ordered_json rec;
    try {
      if (branches[k].branched) {
        try {
          rec = runBranched(k, w);
        } catch (const std::exception&) {
          workers[static_cast<std::size_t>(w)].session.reset();
          throw;
        }
      } else {
        rec = runPoint(req.sweep_file, spec, idx, PointMode::kFull, baselineFor(idx)).record;
      }
    } catch (const std::exception& e) {
      fail(fmt::format("point {}: {}", idx, e.what()));
      return;
    }
    if (rec["error"].is_string() && rec["error"].get<std::string>().find("ends after the run") != std::string::npos) ++windowNotes;
    rec["key"] = expectedKey(idx);
    writeAtomically(out / "points" / pointFile(idx), rec.dump(1) + "\n");  // resume never sees half a point
    const long f = ++finished;
    if (bar) {
      std::lock_guard<std::mutex> lock(ioMutex);
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = el / static_cast<double>(f) * static_cast<double>(todo.size() - f);
      const int w = 30, filled = static_cast<int>(w * (done + f) / std::max(1L, mine));
      std::fprintf(stderr, "\r  [%s%s] %ld/%ld points  ETA %4.0f s ", std::string(filled, '#').c_str(),
                   std::string(w - filled, '.').c_str(), done + f, mine, eta);
    }
  });
  if (bar) std::fprintf(stderr, "\n");
  std::map<long, ordered_json> rows;
  for (auto& [idx, j] : readPoints(out, nullptr))
    if (idx >= 0 && idx < total && j.value("key", std::string()) == expectedKey(idx)) rows[idx] = std::move(j);
  std::signal(SIGINT, previousSigint);
  writeResults(out, rows);
  writeManifest(out, spec.name, inputs, names, total, rows);
  std::cout << fmt::format("{}: {} points in this shard ({} already done, {} run) -> {}", spec.name, mine, done,
                           finished.load(), (out / "results.csv").string())
            << std::endl;
  if (req.branch && !req.quiet && !todo.empty()) {
    std::string msg = fmt::format("crawlsim: {} of {} point(s) branched from {} shared prefix(es)", branched,
                                  todo.size(), std::count_if(groups.begin(), groups.end(), [](const PrefixGroup& g) {
                                    return !g.members.empty();
                                  }));
    if (branched > 0) msg += fmt::format(" at t = {:.3f}..{:.3f} s", firstBranch, lastBranch);
    for (const auto& [why, n] : blockers) msg += fmt::format("; {} from t = 0: {}", n, why);
    std::cerr << msg << "\n";
  }
  if (windowNotes > 0)
    std::cerr << fmt::format("crawlsim: {} point(s): the speed window after the reach does not fit in the run "
                             "(columns empty, reason in `error`); a longer duration evaluates it\n",
                             windowNotes.load());
  if (!firstError.empty()) {
    std::cerr << "crawlsim: " << firstError << "\n";
    return kExitBadInput;
  }
  return kExitOk;
}

// Joins shard folders of one sweep: every folder's manifest must name the same inputs and
// every point's key must match them, so points of different sweeps are never mixed.
int mergeSweeps(const std::vector<std::string>& dirs, const std::string& outDir) {
  const fs::path out(outDir);
  ordered_json first;
  std::string firstDir;
  std::map<long, ordered_json> rows;
  for (const auto& d : dirs) {
    if (!fs::exists(fs::path(d) / "points")) {
      std::cerr << "crawlsim: " << d << ": not a sweep output folder (no points/)\n";
      return kExitBadInput;
    }
    const ordered_json m = readManifest(d);
    if (m.is_null() || !m.contains("inputs_key") || !m.contains("axes") || !m.contains("points_total")) {
      std::cerr << "crawlsim: " << d << ": no readable manifest.json (made by an older crawlsim, or unfinished); "
                << "run its shard again\n";
      return kExitBadInput;
    }
    if (first.is_null()) {
      first = m, firstDir = d;
    } else if (m["inputs_key"] != first["inputs_key"] || m["axes"] != first["axes"] ||
               m["points_total"] != first["points_total"]) {
      SweepInputs in;
      in.parts = first.value("inputs", ordered_json::object());
      std::cerr << "crawlsim: " << d << " and " << firstDir << " are not shards of the same sweep (differ in: "
                << changedInputs(m, in, first["axes"].get<std::vector<std::string>>()) << ")\n";
      return kExitBadInput;
    }
    const auto names = m["axes"].get<std::vector<std::string>>();
    const long total = m["points_total"].get<long>();
    std::vector<fs::path> bad;
    for (auto& [idx, j] : readPoints(d, &bad)) {
      if (idx < 0 || idx >= total || j.value("key", std::string()) != pointKey(m["inputs_key"], names, idx, j)) {
        std::cerr << "crawlsim: " << (fs::path(d) / "points" / pointFile(idx)).string()
                  << ": its key does not match the folder's manifest (a point of another sweep, or edited)\n";
        return kExitBadInput;
      }
      rows[idx] = std::move(j);
    }
    if (!bad.empty()) {
      std::cerr << "crawlsim: " << bad.front().string() << ": not a readable point\n";
      return kExitBadInput;
    }
  }
  if (first.is_null()) {
    std::cerr << "crawlsim: sweep-merge needs at least one folder\n";
    return kExitBadInput;
  }
  // OUT holds exactly the union afterwards: points of anything else are removed from it.
  fs::create_directories(out / "points");
  std::set<std::string> ours;
  for (const auto& [idx, j] : rows) ours.insert(pointFile(idx));
  for (const auto& e : fs::directory_iterator(out / "points"))
    if (e.path().extension() == ".json" && !ours.count(e.path().filename().string())) fs::remove(e.path());
  for (const auto& [idx, j] : rows) writeAtomically(out / "points" / pointFile(idx), j.dump(1) + "\n");
  writeResults(out, rows);
  SweepInputs in;
  in.key = first["inputs_key"].get<std::string>();
  in.parts = first.value("inputs", ordered_json::object());
  const long total = first["points_total"].get<long>();
  writeManifest(out, first.value("sweep", std::string()), in, first["axes"].get<std::vector<std::string>>(), total, rows);
  std::cout << "merged " << dirs.size() << " folders (" << rows.size() << " of " << total << " points) -> "
            << (out / "results.csv").string() << std::endl;
  if (static_cast<long>(rows.size()) < total)
    std::cerr << "crawlsim: " << total - static_cast<long>(rows.size()) << " point(s) of the sweep are in none of the folders\n";
  return kExitOk;
}

}  // namespace crawlsim
