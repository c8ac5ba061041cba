// MarkIndex (issue 14, part 5) against a brute-force scan of the same marks: the same
// indices, in the same order, for random marks and random discs (and anyInDisc); ids as a
// scan finds them; sync after appends, a shrink and a replaced vector.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "control/MarkIndex.h"

using crawlsim::Mark;
using crawlsim::MarkIndex;

namespace {

std::vector<int> bruteDisc(const std::vector<Mark>& marks, double cx, double cy, double r) {
  std::vector<int> out;
  for (std::size_t i = 0; i < marks.size(); ++i)
    if (std::hypot(cx - marks[i].x, cy - marks[i].y) <= r) out.push_back(static_cast<int>(i));
  return out;
}

int bruteId(const std::vector<Mark>& marks, const std::string& id) {
  for (std::size_t i = 0; i < marks.size(); ++i)
    if (marks[i].id == id) return static_cast<int>(i);
  return -1;
}

Mark makeMark(std::mt19937_64& rng, int i) {
  std::uniform_real_distribution<double> x(-3, 40), y(-1.5, 1.5), u(0, 1);
  Mark m;
  m.id = "m" + std::to_string(i);
  const double pick = u(rng);
  if (pick < 0.6) {  // spread over a course
    m.x = x(rng), m.y = y(rng);
  } else if (pick < 0.9) {  // a cluster straddling cell borders (x, y = 0, 0.25, 0.5)
    std::normal_distribution<double> n(0, 0.02);
    m.x = 0.25 * std::round(x(rng) / 0.25) + n(rng), m.y = 0.25 * std::round(y(rng) / 0.25) + n(rng);
  } else if (pick < 0.95) {  // exactly on a cell border
    m.x = 0.25 * std::round(x(rng) / 0.25), m.y = 0.25 * std::round(y(rng) / 0.25);
  } else if (pick < 0.97) {  // far away
    m.x = x(rng) * 1e12, m.y = -1e13;
  } else {  // not a position at all
    m.x = std::numeric_limits<double>::quiet_NaN(), m.y = u(rng) < 0.5 ? 0.0 : INFINITY;
  }
  return m;
}

}  // namespace

TEST(MarkIndex, DiscQueriesEqualABruteForceScan) {
  std::mt19937_64 rng(14);
  std::vector<Mark> marks;
  MarkIndex index;
  std::uniform_real_distribution<double> cx(-4, 41), cy(-2, 2), u(0, 1);
  long nonEmpty = 0, queries = 0;
  for (int round = 0; round < 40; ++round) {
    const int add = round < 20 ? 50 : 400;  // grows the index between queries (sync appends)
    for (int k = 0; k < add; ++k) marks.push_back(makeMark(rng, static_cast<int>(marks.size())));
    index.sync(marks);
    ASSERT_EQ(index.size(), marks.size());
    for (int q = 0; q < 200; ++q) {
      double x = cx(rng), y = cy(rng);
      if (u(rng) < 0.2) {  // centred on a mark: a border case of the distance test
        const Mark& m = marks[static_cast<std::size_t>(u(rng) * static_cast<double>(marks.size()))];
        if (std::isfinite(m.x) && std::isfinite(m.y)) x = m.x, y = m.y;
      }
      const double pick = u(rng);
      const double r = pick < 0.1 ? 0.0 : pick < 0.8 ? 0.5 * u(rng) : pick < 0.95 ? 3 * u(rng) : 1e14;
      std::vector<int> got = {-7};  // queryDisc appends: what was there stays
      index.queryDisc(x, y, r, got);
      ASSERT_EQ(got.front(), -7);
      got.erase(got.begin());
      const std::vector<int> want = bruteDisc(marks, x, y, r);
      ASSERT_EQ(got, want) << "disc (" << x << ", " << y << ") r " << r << " over " << marks.size() << " marks";
      // anyInDisc: the same disc, a predicate on the index (stops at the first).
      const bool anyThird = index.anyInDisc(x, y, r, [](int i) { return i % 3 == 0; });
      ASSERT_EQ(anyThird, std::any_of(want.begin(), want.end(), [](int i) { return i % 3 == 0; }));
      nonEmpty += want.empty() ? 0 : 1;
      ++queries;
    }
  }
  EXPECT_GT(nonEmpty, queries / 4);  // the comparison saw marks, not only empty answers
  std::vector<int> none;
  index.queryDisc(NAN, 0, 1, none);
  index.queryDisc(0, 0, -1, none);
  EXPECT_TRUE(none.empty());
}

TEST(MarkIndex, IdsAsAScanFindsThem) {
  std::mt19937_64 rng(7);
  std::vector<Mark> marks;
  for (int i = 0; i < 3000; ++i) marks.push_back(makeMark(rng, i));
  marks[2000].id = "m17";  // a repeated id: the first one is found
  MarkIndex index;
  index.sync(marks);
  std::uniform_int_distribution<int> pick(0, 4000);
  for (int q = 0; q < 2000; ++q) {
    const std::string id = "m" + std::to_string(pick(rng));
    ASSERT_EQ(index.findId(id), bruteId(marks, id)) << id;
  }
  EXPECT_EQ(index.findId("m17"), 17);
  EXPECT_EQ(index.findId(""), -1);
}

TEST(MarkIndex, SyncFollowsAppendsShrinksAndReplacement) {
  std::mt19937_64 rng(3);
  std::vector<Mark> marks;
  for (int i = 0; i < 500; ++i) marks.push_back(makeMark(rng, i));
  MarkIndex index;
  index.sync(marks);
  auto check = [&] {
    index.sync(marks);
    ASSERT_EQ(index.size(), marks.size());
    for (double x = -3; x < 40; x += 1.7) {
      std::vector<int> got;
      index.queryDisc(x, 0.1, 0.9, got);
      ASSERT_EQ(got, bruteDisc(marks, x, 0.1, 0.9)) << "x " << x;
    }
    for (int i = 0; i < 600; i += 7) ASSERT_EQ(index.findId("m" + std::to_string(i)), bruteId(marks, "m" + std::to_string(i)));
  };
  check();
  marks.resize(200);  // shrunk (e.g. marks().clear() of a baseline)
  check();
  marks.clear();
  check();
  std::vector<Mark> other;  // replaced by a vector of the same size, other marks
  for (int i = 0; i < 200; ++i) other.push_back(makeMark(rng, 1000 + i));
  for (int i = 0; i < 200; ++i) marks.push_back(makeMark(rng, i));
  check();
  marks = other;
  check();
}
