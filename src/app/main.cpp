// crawlsim: one executable, one subcommand per use (run, repl, sweep, snapshot, ...).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "TableReader.h"
#include "app/FigureData.h"
#include "app/ModelInfoCommand.h"
#include "app/OptionChecks.h"
#include "app/ReplCommand.h"
#include "app/RunCommand.h"
#include "app/SnapshotCommand.h"
#include "app/SweepCommand.h"
#include "params/ScenarioOptions.h"

#ifndef CRAWLSIM_VERSION
#define CRAWLSIM_VERSION "0.0.0"
#endif
#ifndef CRAWLSIM_SIMBODY_BUILD
#define CRAWLSIM_SIMBODY_BUILD "system"
#endif

int main(int argc, char** argv) {
  using namespace crawlsim;
  CLI::App app{"crawlsim: a Simbody iCub crawler driven by dynamical-system motor primitives, scripted in Lua"};
  app.set_version_flag("--version", std::string("crawlsim ") + CRAWLSIM_VERSION + " (Simbody 3.7, " +
                                           CRAWLSIM_SIMBODY_BUILD + " build)");
  app.require_subcommand(1);
  app.footer(
      "Exit status: 0 ran and every expectation held; 1 an expectation failed; 2 bad input (option,\n"
      "scenario file, Lua error or instruction budget, unknown or invalid field); 3 the simulation\n"
      "diverged; 130 interrupted (Ctrl-C). The logs written so far stay on disk.");

  RunRequest run;
  double duration = 0;
  std::uint64_t seed = 0;
  std::string out;
  auto* runCmd = app.add_subcommand("run", "Run a scenario headless, as fast as possible");
  runCmd->add_option("scenario", run.scenario, "Scenario script (Lua 5.4)")->required()->check(luaScript("scenario"));
  auto* outOpt = runCmd->add_option("--out", out, "Output folder (default out/<scenario name>/)");
  auto* durOpt = runCmd->add_option("--duration", duration, "Simulated seconds (overrides the scenario's)")
                     ->check(numberIn(1e-3, scenarioOption("duration").max, "s"));
  // The scenario's seed field has the same range (a Lua number holds integers up to 2^53).
  auto* seedOpt = runCmd->add_option("--seed", seed, "Random seed (overrides the scenario's)")
                      ->check(integerIn(0, static_cast<long long>(scenarioOption("seed").max)));
  runCmd->add_flag("--quiet", run.quiet, "No progress line");
  runCmd->add_flag("--viz", run.viz, "Show the 3D view (needs a display)");

  ReplRequest repl;
  auto* replCmd = app.add_subcommand("repl", "A Lua prompt beside the simulation (statements from stdin when it is not a terminal)");
  replCmd->add_option("scenario", repl.scenario, "Scenario script to start from (optional)")->check(luaScript("scenario"));
  replCmd->add_flag("--viz", repl.viz, "Show the 3D view (needs a display)");

  SweepRequest sweep;
  std::string shard = "1/1";
  auto* sweepCmd = app.add_subcommand("sweep", "Run every point of a sweep (independent, deterministic runs)");
  sweepCmd->add_option("sweep", sweep.sweep_file, "Sweep script (Lua 5.4)")->required()->check(luaScript("sweep"));
  sweepCmd->add_option("--out", sweep.out_dir, "Output folder (results.csv, points/)")->required();
  sweepCmd->add_option("--jobs", sweep.jobs, "Parallel runs (default: all cores)")->check(integerIn(1, 256));
  sweepCmd->add_option("--shard", shard, "Run only the I-th of N disjoint slices, as I/N")->check(shardSpec(100000));
  sweepCmd->add_flag("--quiet", sweep.quiet, "No progress bar");
  bool noBranch = false;
  sweepCmd->add_flag("--no-branch", noBranch,
                     "Run every point from t = 0 (by default points branch from a shared mark-free prefix; same results)");
  std::vector<std::string> mergeDirs;
  std::string mergeOut;
  auto* mergeCmd = app.add_subcommand("sweep-merge", "Join the output folders of sweep shards");
  mergeCmd->add_option("dirs", mergeDirs, "Shard output folders")->required();
  mergeCmd->add_option("--out", mergeOut, "Merged output folder")->required();

  SnapshotRequest snap;
  auto* snapCmd = addSnapshotSubcommand(app, snap);

  std::string figOut;
  double figGamma = 5.0;
  auto* figCmd = app.add_subcommand("figure-data", "Write the data of a paper figure that needs no robot");
  auto* discCmd = figCmd->add_subcommand("discrete", "Fig. 5: the discrete primitive on g = 0.1 [2,4] s, -0.2 [4,8] s");
  discCmd->add_option("--out", figOut, "CSV file (t,u,v,g)")->required();
  discCmd->add_option("--gamma", figGamma, "discrete.gamma (1/s)")->check(numberIn(0.5, 200.0, "1/s"));
  figCmd->require_subcommand(1);

  ModelInfoRequest info;
  auto* infoCmd = app.add_subcommand("model-info", "Read a URDF robot description and report its mass, dof and joints");
  infoCmd->add_option("file", info.file, "URDF file")->required();
  infoCmd->add_flag("--joints", info.joints, "Also list every movable joint (limits, effort, line)");

  // A mistyped command gets the nearest one (CLI11 would only say one is required).
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      const std::string near = nearestName(argv[1], names);
      std::string all;
      for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
      std::cerr << "crawlsim: unknown command '" << argv[1] << "'"
                << (near.empty() ? "" : " (did you mean '" + near + "'?)") << "; the commands are " << all
                << "\nRun with --help for more information.\n";
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : kExitBadInput;
  }
  if (runCmd->parsed()) {
    if (*outOpt) run.out_dir = out;
    if (*durOpt) run.duration = duration;
    if (*seedOpt) run.seed = seed;
    return runScenario(run);
  }
  if (replCmd->parsed()) return runRepl(repl);
  if (snapCmd->parsed()) return runSnapshot(snap, argc, argv);
  if (sweepCmd->parsed()) {
    if (std::sscanf(shard.c_str(), "%d/%d", &sweep.shard_index, &sweep.shard_count) != 2) {
      std::cerr << "crawlsim: --shard must be I/N, got '" << shard << "'\n";
      return kExitBadInput;
    }
    sweep.branch = !noBranch;
    return runSweep(sweep);
  }
  if (mergeCmd->parsed()) return mergeSweeps(mergeDirs, mergeOut);
  if (infoCmd->parsed()) return runModelInfo(info);
  if (discCmd->parsed()) return writeDiscreteFigureData(figOut, figGamma, 10.0, 0.001);
  return kExitBadInput;
}
