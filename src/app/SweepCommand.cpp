#include "app/SweepCommand.h"
#include "app/ScenarioSession.h"

#include <lauxlib.h>
#include <lua.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "TableReader.h"
#include "app/RunCommand.h"
#include "model/ModelLoader.h"
#include "sim/Simulation.h"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace crawlsim {
namespace {

// One axis value: a number or a string (e.g. the hand).
struct AxisValue {
  bool is_number = true;
  double number = 0;
  std::string text;
  ordered_json toJson() const { return is_number ? ordered_json(number) : ordered_json(text); }
};

struct Axis {
  std::string name;
  std::vector<AxisValue> values;
};

struct SweepSpec {
  std::string name;
  std::string base;     // base scenario, resolved path
  double duration = 0;  // 0: the base scenario's
  std::vector<Axis> axes;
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
  if (s.duration < 0 || s.duration > 3600) t.fail("duration", "must be in [0, 3600] s");
  lua_getfield(L, -1, "setup");
  if (!lua_isnil(L, -1) && !lua_isfunction(L, -1)) t.fail("setup", "must be a function(point)");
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
          av.is_number = false;
          av.text = lua_tostring(L, -1);
        } else {
          v.fail(std::to_string(k).c_str(), "must be a number or a string");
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

struct Baseline {
  std::vector<Touchdown> touchdowns;
  std::vector<std::pair<double, double>> travel;  // (t, distance) every 10 ms
};

// Runs one scenario (the base, with the sweep's point applied) and returns its record.
ordered_json runPoint(const std::string& sweepFile, const SweepSpec& spec, long index, const Baseline* baseline,
                      Baseline* recordBaseline) {
  ScenarioSession session(spec.base);
  LuaSandbox& lua = session.lua();
  ScenarioApi& api = session.api();
  installSweepGlobals(lua.get());
  lua_State* L = lua.get();
  lua.runFile(sweepFile, 0);  // defines sweep{} (and helpers) in this point's state
  lua_settop(L, 0);
  session.load();
  const auto values = pointValues(spec, index);
  ordered_json rec;
  rec["index"] = index;
  if (recordBaseline == nullptr) {
    // The point's table, the baseline's natural landings, then live parameters and setup.
    lua_newtable(L);
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      if (values[a].is_number) lua_pushnumber(L, values[a].number);
      else lua_pushstring(L, values[a].text.c_str());
      lua_setfield(L, -2, spec.axes[a].name.c_str());
      rec[spec.axes[a].name] = values[a].toJson();
    }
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
    // Dotted axis names are live parameters: "cpg.mu" = 0.25.
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      const auto dot = spec.axes[a].name.find('.');
      if (dot == std::string::npos || !values[a].is_number) continue;
      const std::string code = spec.axes[a].name + " = " + fmt::format("{:.17g}", values[a].number);
      lua.runString(code, "=sweep axis " + spec.axes[a].name, 0);
    }
    lua_getfield(L, LUA_REGISTRYINDEX, "crawlsim.sweep");
    lua_getfield(L, -1, "setup");
    lua_remove(L, -2);
    if (lua_isfunction(L, -1)) {
      lua_getglobal(L, "point");
      lua.protectedCall(1, 0, "sweep setup of point " + std::to_string(index));
    } else {
      lua_pop(L, 1);
    }
  }
  ScenarioConfig& cfg = api.config();
  if (spec.duration > 0) cfg.duration = spec.duration;
  Simulation& sim = session.start();
  if (recordBaseline) sim.controller().decision().marks().clear();  // the baseline crawls without marks
  std::string error;
  const long steps = std::lround(cfg.duration / cfg.step);
  try {
    api.runDue();
    for (long n = 1; n <= steps; ++n) {
      sim.step();
      api.onStep(sim.controller().decision().takeEvents());
      api.runDue();
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  const auto& met = sim.metrics();
  if (recordBaseline) {
    recordBaseline->touchdowns = met.touchdowns();
    for (double t = 0; t <= sim.getTime() + 1e-9; t += 0.01) recordBaseline->travel.emplace_back(t, met.distanceBetween(0, t));
    return rec;
  }
  const auto& marks = sim.controller().decision().marks();
  const Mark* m = marks.empty() ? nullptr : &marks.front();
  rec["reached"] = m && m->reached;
  rec["used_hand"] = m && m->used_hand ? ordered_json(std::string(handName(*m->used_hand))) : ordered_json(nullptr);
  rec["error_m"] = m && m->error_m ? ordered_json(*m->error_m) : ordered_json(nullptr);
  rec["fell"] = met.fell();
  rec["fall_time_s"] = met.fallTime() ? ordered_json(*met.fallTime()) : ordered_json(nullptr);
  rec["unsafe_skips"] = m ? m->unsafe_skips : 0;  // swings the safety check refused the reach
  // Speed over 3 s before the reach and 5 s after its end; recovery = how much of the
  // plain crawl's travel over those 5 s this run made (1 = no lasting cost).
  const double tReach = m && m->reach_start_s ? *m->reach_start_s : NAN;
  const double tEnd = m && m->reached_s ? *m->reached_s : (m && m->touchdown_s ? *m->touchdown_s + 0.6 : NAN);
  auto speed = [&](double a, double b) { return (b > a && b <= sim.getTime() + 1e-9) ? met.distanceBetween(a, b) / (b - a) : NAN; };
  auto plainSpeed = [&](double a, double b) {
    auto at = [&](double t) {
      for (const auto& p : baseline->travel) if (p.first >= t - 1e-9) return p.second;
      return baseline->travel.empty() ? 0.0 : baseline->travel.back().second;
    };
    return (b > a) ? (at(b) - at(a)) / (b - a) : NAN;
  };
  auto num = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  rec["speed_before_mps"] = num(speed(tReach - 3.0, tReach));
  rec["speed_after_mps"] = num(speed(tEnd, tEnd + 5.0));
  rec["speed_after_plain_mps"] = num(plainSpeed(tEnd, tEnd + 5.0));
  rec["recovery_ratio"] = num(speed(tEnd, tEnd + 5.0) / plainSpeed(tEnd, tEnd + 5.0));
  // Time to recover the gait: from the reach's end until the speed over one gait cycle
  // (1 s window) is back to 95 % of the plain crawl's over the same window.
  double recovery = NAN;
  if (std::isfinite(tEnd) && !met.fell()) {
    constexpr double kWindow = 1.0, kEvery = 0.05;
    for (double t = tEnd; t + kWindow <= sim.getTime() + 1e-9; t += kEvery) {
      if (speed(t, t + kWindow) >= 0.95 * plainSpeed(t, t + kWindow)) {
        recovery = t - tEnd;
        break;
      }
    }
  }
  rec["recovery_time_s"] = num(recovery);
  rec["distance_m"] = met.distance();
  rec["error"] = error.empty() ? ordered_json(nullptr) : ordered_json(error);
  return rec;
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

// results.csv from every points/*.json in dir, sorted by index: identical whatever the
// number of jobs or shards that produced them.
void writeResults(const fs::path& dir) {
  std::map<long, ordered_json> rows;
  for (const auto& e : fs::directory_iterator(dir / "points")) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    ordered_json j = ordered_json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.contains("index")) continue;
    rows[j["index"].get<long>()] = j;
  }
  std::ofstream out(dir / "results.csv", std::ios::binary);
  if (rows.empty()) return;
  std::vector<std::string> cols;
  for (auto it = rows.begin()->second.begin(); it != rows.begin()->second.end(); ++it) cols.push_back(it.key());
  for (std::size_t i = 0; i < cols.size(); ++i) out << cols[i] << (i + 1 < cols.size() ? "," : "\n");
  for (const auto& [idx, j] : rows) {
    for (std::size_t i = 0; i < cols.size(); ++i)
      out << (j.contains(cols[i]) ? csvCell(j[cols[i]]) : "") << (i + 1 < cols.size() ? "," : "\n");
  }
}

// Ctrl-C during a sweep: the workers take no new point, the run stops at once (finished
// points are whole files: written to .tmp, then renamed) and says how to resume.
std::atomic<bool> g_sweepInterrupted{false};  // lock-free: set by the handler, read by the workers
void onSweepSigint(int) { g_sweepInterrupted = true; }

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
  try {
    ControllerParams params;
    LuaSandbox lua({}, 1);
    installSweepGlobals(lua.get());
    ScenarioApi api(lua, params);  // the scenario API exists (setup functions may use it)
    lua.runFile(req.sweep_file, 0);
    spec = readSweepSpec(lua, req.sweep_file);
    if (!fs::exists(spec.base)) throw LuaError(req.sweep_file + ": base scenario " + spec.base + " not found");
  } catch (const LuaError& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
    return kExitBadInput;
  }
  const fs::path out(req.out_dir);
  fs::create_directories(out / "points");
  const long total = pointCount(spec);
  std::vector<long> todo;
  long done = 0, mine = 0;
  for (long i = 0; i < total; ++i) {
    if (i % req.shard_count != req.shard_index - 1) continue;
    ++mine;
    if (fs::exists(out / "points" / fmt::format("{:06d}.json", i))) ++done;  // resume
    else todo.push_back(i);
  }
  g_sweepInterrupted = false;
  const auto previousSigint = std::signal(SIGINT, onSweepSigint);
  Baseline baseline;
  try {
    runPoint(req.sweep_file, spec, 0, nullptr, &baseline);
  } catch (const std::exception& e) {
    std::cerr << "crawlsim: baseline run of " << spec.base << " failed: " << e.what() << "\n";
    return kExitBadInput;
  }
  const int jobs = req.jobs > 0 ? req.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::size_t> next{0};
  std::atomic<long> finished{0};
  std::mutex ioMutex;
  std::string firstError;
  const bool bar = !req.quiet && isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<int> running{0};
  auto worker = [&] {
    struct Leave {
      std::atomic<int>& n;
      ~Leave() { --n; }
    } leave{running};
    for (;;) {
      if (g_sweepInterrupted) return;
      const std::size_t k = next++;
      if (k >= todo.size()) return;
      const long idx = todo[k];
      ordered_json rec;
      try {
        rec = runPoint(req.sweep_file, spec, idx, &baseline, nullptr);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(ioMutex);
        if (firstError.empty()) firstError = fmt::format("point {}: {}", idx, e.what());
        continue;
      }
      const fs::path tmp = out / "points" / fmt::format("{:06d}.json.tmp", idx);
      { std::ofstream(tmp) << rec.dump(1) << "\n"; }
      fs::rename(tmp, out / "points" / fmt::format("{:06d}.json", idx));  // atomic: resume never sees half a point
      const long f = ++finished;
      if (bar) {
        std::lock_guard<std::mutex> lock(ioMutex);
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double eta = el / static_cast<double>(f) * static_cast<double>(todo.size() - f);
        const int w = 30, filled = static_cast<int>(w * (done + f) / std::max(1L, mine));
        std::fprintf(stderr, "\r  [%s%s] %ld/%ld points  ETA %4.0f s ", std::string(filled, '#').c_str(),
                     std::string(w - filled, '.').c_str(), done + f, mine, eta);
      }
    }
  };
  std::vector<std::thread> pool;
  const int threads = std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, todo.size())));
  running = threads;
  for (int j = 0; j < threads; ++j) pool.emplace_back(worker);
  while (running > 0 && !g_sweepInterrupted) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (g_sweepInterrupted) {
    // The points still running are dropped (their threads end with the process).
    if (bar) std::fprintf(stderr, "\n");
    std::cerr << fmt::format("crawlsim: sweep interrupted: {} of {} points of this shard done ({} in this run), kept in {}\n"
                             "crawlsim: resume with: {}\n",
                             done + finished.load(), mine, finished.load(), (out / "points").string(), resumeCommand(req));
    std::cerr.flush();
    std::cout.flush();
    std::_Exit(kExitInterrupted);
  }
  for (auto& th : pool) th.join();
  std::signal(SIGINT, previousSigint);
  if (bar) std::fprintf(stderr, "\n");
  writeResults(out);
  std::cout << fmt::format("{}: {} points in this shard ({} already done, {} run) -> {}", spec.name, mine, done,
                           finished.load(), (out / "results.csv").string())
            << std::endl;
  if (!firstError.empty()) {
    std::cerr << "crawlsim: " << firstError << "\n";
    return kExitBadInput;
  }
  return kExitOk;
}

int mergeSweeps(const std::vector<std::string>& dirs, const std::string& outDir) {
  const fs::path out(outDir);
  fs::create_directories(out / "points");
  for (const auto& d : dirs) {
    if (!fs::exists(fs::path(d) / "points")) {
      std::cerr << "crawlsim: " << d << ": not a sweep output folder (no points/)\n";
      return kExitBadInput;
    }
    for (const auto& e : fs::directory_iterator(fs::path(d) / "points"))
      if (e.path().extension() == ".json")
        fs::copy_file(e.path(), out / "points" / e.path().filename(), fs::copy_options::overwrite_existing);
  }
  writeResults(out);
  std::cout << "merged " << dirs.size() << " folders -> " << (out / "results.csv").string() << std::endl;
  return kExitOk;
}

}  // namespace crawlsim
