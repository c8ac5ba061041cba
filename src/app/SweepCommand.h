#pragma once
// `crawlsim sweep SWEEP.lua --out DIR [--jobs N] [--shard I/N]`: the systematic study the
// paper left as future work. Every point of the sweep is an independent, deterministic
// run (identical to running it alone); points run in parallel threads, a shard runs only
// its slice, finished points are kept and skipped on resume, `sweep-merge` joins shards.
#include <string>
#include <vector>

namespace crawlsim {

struct SweepRequest {
  std::string sweep_file;
  std::string out_dir;
  int jobs = 0;            // 0 = all cores
  int shard_index = 1;     // 1-based
  int shard_count = 1;
  bool quiet = false;
  // Points whose runs equal a shared mark-free prefix up to some step branch from one
  // snapshot of it (same results.csv); false runs every point from t = 0.
  bool branch = true;
};

int runSweep(const SweepRequest& request);
int mergeSweeps(const std::vector<std::string>& dirs, const std::string& out_dir);

}  // namespace crawlsim
