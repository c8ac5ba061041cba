// The 3D view (issue 5): `crawlsim snapshot` renders PNGs under Xvfb, and `--viz` with no
// display says so in one line and carries on headless.
#include <gtest/gtest.h>

#include "support/Process.h"
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

using Result = crawlsim::test::CommandResult;

using crawlsim::test::runShell;

// crawlsim with DISPLAY removed from its environment.
Result runHeadless(const std::string& args) { return runShell("env -u DISPLAY " + std::string(CRAWLSIM_EXE) + " " + args); }

bool onPath(const std::string& tool) { return runShell("command -v " + tool).code == 0; }

std::string scenario(const std::string& name) { return std::string(CRAWLSIM_SOURCE_DIR) + "/scenarios/" + name; }

fs::path outDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("crawlsim_viz_" + name);
  fs::remove_all(d);
  return d;
}

// Width and height from a PNG's IHDR chunk; false if the file is not a PNG.
bool pngSize(const fs::path& file, unsigned& w, unsigned& h) {
  std::ifstream in(file, std::ios::binary);
  unsigned char b[24] = {};
  if (!in.read(reinterpret_cast<char*>(b), sizeof b)) return false;
  const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!std::equal(sig, sig + 8, b) || std::string(reinterpret_cast<char*>(b + 12), 4) != "IHDR") return false;
  w = (b[16] << 24) | (b[17] << 16) | (b[18] << 8) | b[19];
  h = (b[20] << 24) | (b[21] << 16) | (b[22] << 8) | b[23];
  return true;
}

const char* kHeadless = "crawlsim: no display; running headless";

int countOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

}  // namespace

// Under no DISPLAY, snapshot re-runs itself under xvfb-run: one PNG per time, of the
// requested size, with a real picture in it (many colours: sky, ground, robot, mark).
TEST(Viz, SnapshotWritesPngsUnderXvfb) {
  ASSERT_TRUE(onPath("xvfb-run")) << "xvfb-run is missing: install the xvfb and xauth packages (tools/setup.sh does)";
  ASSERT_TRUE(onPath("xwd")) << "xwd is missing: install x11-apps (tools/setup.sh does)";
  ASSERT_TRUE(onPath("convert")) << "convert is missing: install imagemagick (tools/setup.sh does)";
  const fs::path out = outDir("snapshot");
  const auto r = runHeadless("snapshot " + scenario("single_mark.lua") + " --at 1,2.5 --out " + out.string() +
                             " --size 320x240");
  ASSERT_EQ(r.code, 0) << r.output;
  std::string previous;
  for (const char* name : {"snapshot_1.000.png", "snapshot_2.500.png"}) {
    const fs::path png = out / name;
    ASSERT_TRUE(fs::exists(png)) << png << "\n" << r.output;
    EXPECT_GT(fs::file_size(png), 1000u) << png;
    unsigned w = 0, h = 0;
    ASSERT_TRUE(pngSize(png, w, h)) << png << " is not a PNG";
    EXPECT_EQ(w, 320u);
    EXPECT_EQ(h, 240u);
    const auto colours = runShell("convert " + png.string() + " -format %k info:");
    ASSERT_EQ(colours.code, 0) << colours.output;
    EXPECT_GT(std::atoi(colours.output.c_str()), 100) << png << " has " << colours.output << " colours";
    std::ifstream in(png, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(bytes, previous) << "two times gave the same picture";
    previous = bytes;
  }
  // No temporary files left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(out)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 2);
}

// Pixels of the viewer's time label colour (orange, #FF8000) in the top-left corner where
// the label is drawn (10 px from the left, baseline 25 px from the top); -1 on error.
int labelPixels(const fs::path& png) {
  const auto r = runShell("convert " + png.string() + " -crop 200x40+0+0 +repage txt:- | grep -c '#FF8000'");
  return r.output.empty() ? -1 : std::atoi(r.output.c_str());
}

// Issue 13: --size renders the viewer's window at that size (not a rescale, no crop): the
// PNG has those dimensions, and the time label (a bitmap font at a fixed pixel place) has
// exactly the pixels it has in the 800x600 shot, so it is whole.
TEST(Viz, SnapshotRendersAtTheSizeAsked) {
  ASSERT_TRUE(onPath("xdotool")) << "xdotool is missing (tools/setup.sh installs it)";
  int reference = -1;
  for (const auto& [w, h] : {std::pair<unsigned, unsigned>{800, 600}, {1280, 960}, {1000, 700}}) {
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    SCOPED_TRACE(size);
    const fs::path out = outDir("size_" + size);
    const auto r = runHeadless("snapshot " + scenario("single_mark.lua") + " --at 4.8 --out " + out.string() + " --size " + size);
    ASSERT_EQ(r.code, 0) << r.output;
    const fs::path png = out / "snapshot_4.800.png";
    unsigned pw = 0, ph = 0;
    ASSERT_TRUE(pngSize(png, pw, ph)) << png << " is not a PNG";
    EXPECT_EQ(pw, w);
    EXPECT_EQ(ph, h);
    const int label = labelPixels(png);
    if (reference < 0) {
      reference = label;
      EXPECT_GT(reference, 300) << "no time label in the 800x600 shot";
    } else {
      EXPECT_EQ(label, reference) << "the time label differs from the 800x600 one";
    }
  }
}

TEST(Viz, SnapshotRejectsBadSize) {
  const auto r = runHeadless("snapshot " + scenario("crawl.lua") + " --at 1 --out " + outDir("badsize").string() +
                             " --size 12");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--size"), std::string::npos) << r.output;
}

// --viz with no display: one line saying so, then the run as usual (outputs written).
TEST(Viz, RunWithVizAndNoDisplayRunsHeadless) {
  const fs::path out = outDir("run");
  const auto r = runHeadless("run " + scenario("crawl.lua") + " --viz --duration 1 --quiet --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(countOf(r.output, kHeadless), 1) << r.output;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "trajectory.csv"));
}

TEST(Viz, ReplWithVizAndNoDisplayRunsHeadless) {
  const auto r = runShell("printf 'sim.step(0.5)\\nprint(sim.time)\\n' | env -u DISPLAY " + std::string(CRAWLSIM_EXE) +
                          " repl " + scenario("crawl.lua") + " --viz");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(countOf(r.output, kHeadless), 1) << r.output;
  EXPECT_NE(r.output.find("0.5"), std::string::npos) << r.output;
}
