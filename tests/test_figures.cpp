// The figures' scenarios show what their figure is meant to show.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/Process.h"

namespace {
namespace fs = std::filesystem;

// Column `name` of a CSV with a header row.
std::vector<double> readColumn(const fs::path& csv, const std::string& name) {
  std::ifstream in(csv);
  std::string line, cell;
  std::getline(in, line);
  std::istringstream header(line);
  int col = -1;
  for (int i = 0; std::getline(header, cell, ','); ++i)
    if (cell == name) col = i;
  if (col < 0) throw std::runtime_error(csv.string() + ": no column " + name);
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (int i = 0; std::getline(row, cell, ','); ++i)
      if (i == col) out.push_back(std::stod(cell));
  }
  return out;
}

// Fig. 6 (rhythmic + discrete = target): the discrete correction must be of the order of
// the rhythmic movement it is added to, as in the paper (1.5 rad of demand against a
// 1.0 rad rhythmic value), not a ripple on it: at least half the rhythmic amplitude.
TEST(Figures, Fig6CorrectionIsOfTheOrderOfTheRhythm) {
  const fs::path out = fs::temp_directory_path() / "crawlsim_fig6";
  fs::remove_all(out);
  const auto r = crawlsim::test::runShell(std::string(CRAWLSIM_EXE) + " run " + CRAWLSIM_SOURCE_DIR +
                                          "/scenarios/fig6_large_correction.lua --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto discrete = readColumn(out / "trajectory.csv", "left_shoulder_flex_discrete");
  const auto rhythmic = readColumn(out / "trajectory.csv", "left_shoulder_flex_rhythmic");
  ASSERT_FALSE(discrete.empty());
  double peak = 0;
  for (double d : discrete) peak = std::max(peak, std::abs(d));
  const auto [lo, hi] = std::minmax_element(rhythmic.begin(), rhythmic.end());
  const double amplitude = 0.5 * (*hi - *lo);
  std::printf("[ measured ] discrete flexion peak %.3f rad, rhythmic amplitude %.3f rad\n", peak, amplitude);
  EXPECT_GE(peak, 0.5 * amplitude);
}

}  // namespace
