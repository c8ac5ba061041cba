#pragma once
// Marks found by position and by id without looking at all of them (issue 14, part 5): a
// course of 100 000 marks costs a step what a course of ten does. A uniform grid over the
// ground (cell -> indices of the marks whose centre lies in it) answers "which marks are
// within r of this point", a hash of ids answers "is this id taken".
//
// The index does not own the marks: it indexes a std::vector<Mark> by position in it.
// sync() brings it up to date in O(1) per mark appended since the last call (amortized),
// and rebuilds it when the vector shrank or was replaced (its last indexed mark has another
// id). Moving a mark in place is not seen: marks are never moved (Mark.h: the outcome
// changes, the position does not).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "control/Mark.h"

namespace crawlsim {

class MarkIndex {
 public:
  // About the reach distance (0.12 m default): a query disc touches at most 4 cells, and a
  // cell of a dense course (10 marks per m^2 of ground) holds a few marks.
  static constexpr double kCell = 0.25;  // m

  // A query radius a hair larger than r, so that a disc test done elsewhere with the same
  // formula (hypot(cx - x, cy - y) <= r) can never keep a mark the index left out.
  static double withSlack(double r) { return r * (1 + 1e-12) + 1e-12; }

  void clear() {
    cells_.clear();
    celled_ = 0;
    points_.clear();
    id_chars_.clear();
    id_start_.assign(1, 0);
    slots_.clear();
    count_ = 0;
    last_id_.clear();
  }

  // Ids and positions now; the grid cells when a disc is first asked for (an index used
  // for ids alone, as the scripting layer's, never builds them) or at buildCells().
  void sync(const std::vector<Mark>& marks) {
    if (marks.size() < count_ || (count_ > 0 && marks[count_ - 1].id != last_id_)) clear();
    if (marks.size() == count_) return;
    for (std::size_t i = count_; i < marks.size(); ++i) add(marks[i], static_cast<int>(i));
    count_ = marks.size();
    last_id_ = marks[count_ - 1].id;
  }

  // The grid cells of every mark synced so far (the decision layer builds them as marks
  // are added, so that a run's first scan does not).
  void buildCells() const {
    for (; celled_ < points_.size(); ++celled_) {
      const Point& p = points_[celled_];
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;  // within no disc
      Cell& c = cells_[key(cellOf(p.x), cellOf(p.y))];
      c.ids.push_back(static_cast<int>(celled_));
      c.points.push_back(p);
    }
  }

  std::size_t size() const { return count_; }

  // Index of the first mark with this id, -1 if none (as of the last sync).
  int findId(const std::string& id) const {
    if (slots_.empty()) return -1;
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t k = hashOf(id) & mask;; k = (k + 1) & mask) {
      const int i = slots_[k];
      if (i < 0) return -1;
      if (idOf(i) == id) return i;
    }
  }

  // Whether some mark with std::hypot(cx - x, cy - y) <= r satisfies pred(index); stops at
  // the first.
  template <class Pred>
  bool anyInDisc(double cx, double cy, double r, Pred pred) const {
    buildCells();
    if (!(r >= 0) || !std::isfinite(cx) || !std::isfinite(cy) || cells_.empty()) return false;
    auto scan = [&](const Cell& c) {
      for (std::size_t k = 0; k < c.ids.size(); ++k)
        if (std::hypot(cx - c.points[k].x, cy - c.points[k].y) <= r && pred(c.ids[k])) return true;
      return false;
    };
    const std::int64_t x0 = cellOf(cx - r), x1 = cellOf(cx + r), y0 = cellOf(cy - r), y1 = cellOf(cy + r);
    const double span = (static_cast<double>(x1 - x0) + 1) * (static_cast<double>(y1 - y0) + 1);
    if (span > static_cast<double>(cells_.size())) {
      for (const auto& [key, cell] : cells_)
        if (scan(cell)) return true;
      return false;
    }
    for (std::int64_t ix = x0; ix <= x1; ++ix)
      for (std::int64_t iy = y0; iy <= y1; ++iy) {
        const auto it = cells_.find(key(ix, iy));
        if (it != cells_.end() && scan(it->second)) return true;
      }
    return false;
  }

  // Appends to `out`, in ascending order, the indices of the marks with
  // std::hypot(cx - x, cy - y) <= r (never a mark with a non-finite position).
  void queryDisc(double cx, double cy, double r, std::vector<int>& out) const {
    buildCells();
    if (!(r >= 0) || !std::isfinite(cx) || !std::isfinite(cy) || cells_.empty()) return;
    const std::size_t first = out.size();
    auto take = [&](const std::vector<int>& ids, const std::vector<Point>& pts) {
      for (std::size_t k = 0; k < ids.size(); ++k)
        if (std::hypot(cx - pts[k].x, cy - pts[k].y) <= r) out.push_back(ids[k]);
    };
    const std::int64_t x0 = cellOf(cx - r), x1 = cellOf(cx + r), y0 = cellOf(cy - r), y1 = cellOf(cy + r);
    const double span = (static_cast<double>(x1 - x0) + 1) * (static_cast<double>(y1 - y0) + 1);
    if (span > static_cast<double>(cells_.size())) {  // a disc wider than the course: every cell
      for (const auto& [key, cell] : cells_) take(cell.ids, cell.points);
    } else {
      for (std::int64_t ix = x0; ix <= x1; ++ix)
        for (std::int64_t iy = y0; iy <= y1; ++iy) {
          const auto it = cells_.find(key(ix, iy));
          if (it != cells_.end()) take(it->second.ids, it->second.points);
        }
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
  }

  // Cells are clamped to a 32-bit range (+-5e8 m at 0.25 m): the key stays one-to-one, and
  // a mark beyond sits in an edge cell, still found by the exact distance test.
  static std::int64_t cellOf(double v) {
    constexpr double kLimit = 2147483000.0;
    return static_cast<std::int64_t>(std::floor(std::clamp(v / kCell, -kLimit, kLimit)));
  }
  static std::uint64_t key(std::int64_t ix, std::int64_t iy) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(static_cast<std::int32_t>(ix))) << 32) |
           static_cast<std::uint32_t>(static_cast<std::int32_t>(iy));
  }

 private:
  struct Point {
    double x, y;
  };
  struct Cell {
    std::vector<int> ids;       // indices into the marks, ascending (appended in order)
    std::vector<Point> points;  // their centres, side by side: a query reads no Mark
  };

  static std::size_t hashOf(std::string_view id) { return std::hash<std::string_view>{}(id); }
  std::string_view idOf(int i) const {
    const std::size_t b = id_start_[static_cast<std::size_t>(i)], e = id_start_[static_cast<std::size_t>(i) + 1];
    return std::string_view(id_chars_).substr(b, e - b);
  }

  // The ids live in one string (id_start_ delimits them) and an open-addressing table of
  // mark indices finds them: no allocation per mark, and a copy (a run's snapshot) is a
  // few vector copies.
  void add(const Mark& m, int i) {
    id_chars_ += m.id;
    id_start_.push_back(id_chars_.size());
    points_.push_back({m.x, m.y});
    if (2 * (static_cast<std::size_t>(i) + 1) > slots_.size()) {  // load <= 1/2: rehash into twice the slots
      std::vector<int> old;
      old.swap(slots_);
      slots_.assign(std::max<std::size_t>(16, 2 * old.size()), -1);
      for (const int j : old)
        if (j >= 0) place(j);
    }
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t k = hashOf(m.id) & mask;; k = (k + 1) & mask) {
      const int j = slots_[k];
      if (j < 0) {
        slots_[k] = i;
        return;
      }
      if (idOf(j) == m.id) return;  // the first of a repeated id wins, as a front-to-back scan finds it
    }
  }
  void place(int j) {  // rehash: the ids placed are distinct
    const std::size_t mask = slots_.size() - 1;
    std::size_t k = hashOf(idOf(j)) & mask;
    while (slots_[k] >= 0) k = (k + 1) & mask;
    slots_[k] = j;
  }

  mutable std::unordered_map<std::uint64_t, Cell> cells_;
  mutable std::size_t celled_ = 0;  // points_ [0, celled_) are in cells_
  std::vector<Point> points_;       // every synced mark's centre
  std::string id_chars_;
  std::vector<std::size_t> id_start_{0};  // mark i's id is id_chars_[id_start_[i], id_start_[i + 1])
  std::vector<int> slots_;                // mark indices, -1 empty; a power of two long
  std::size_t count_ = 0;
  std::string last_id_;
};

// The marks still to be passed, by x: which marks may lie behind a line across the course
// (the decision layer's "passed" test, both hands kPassedBehind ahead of the mark along the
// heading) without looking at those ahead. A mark leaves it (retire) once inactive, reached
// or passed, which it stays until the decision layer's reset(), which clears this. sync()
// follows the marks as MarkIndex does.
class MarkFront {
 public:
  void clear() {
    live_.clear();
    cells_.clear();
    odd_.clear();
    count_ = 0;
    last_id_.clear();
    max_abs_y_ = 0;
  }

  void sync(const std::vector<Mark>& marks) {
    if (marks.size() < count_ || (count_ > 0 && marks[count_ - 1].id != last_id_)) clear();
    for (std::size_t i = count_; i < marks.size(); ++i) {
      const Mark& m = marks[i];
      if (!m.active || m.reached || m.passed) continue;
      const int k = static_cast<int>(i);
      if (!std::isfinite(m.x) || !std::isfinite(m.y)) {
        odd_.push_back(k);  // always looked at: the caller's exact test decides
        continue;
      }
      live_.emplace(m.x, k);
      const std::int64_t ix = MarkIndex::cellOf(m.x), iy = MarkIndex::cellOf(m.y);
      Cell& c = cells_[MarkIndex::key(ix, iy)];
      c.ix = ix, c.iy = iy;
      c.ids.push_back(k);
      max_abs_y_ = std::max(max_abs_y_, std::abs(m.y));
    }
    count_ = marks.size();
    if (count_ > 0) last_id_ = marks[count_ - 1].id;
  }

  // An upper bound of |y| over the marks still to be passed.
  double getMaxAbsY() const { return max_abs_y_; }

  // The index of a mark still to be passed (active, not reached, not passed) with
  // std::hypot(cx - x, cy - y) <= r, -1 if none (the decision layer's test whether a scan
  // can have a candidate). The marks met that are no longer to be passed leave their cell
  // (as visitHalfPlane drops them), so a course left behind is not scanned again. `marks`
  // is the vector last synced.
  int findLiveInDisc(const std::vector<Mark>& marks, double cx, double cy, double r) {
    if (!(r >= 0) || !std::isfinite(cx) || !std::isfinite(cy) || cells_.empty()) return -1;
    int found = -1;
    auto scan = [&](Cell& c) {  // drops the marks retired, stops at the first live one in the disc
      auto& ids = c.ids;
      std::size_t keep = 0;
      for (std::size_t k = 0; k < ids.size(); ++k) {
        const int i = ids[k];
        const Mark& m = marks[static_cast<std::size_t>(i)];
        if (!m.active || m.reached || m.passed) continue;
        ids[keep++] = i;
        if (std::hypot(cx - m.x, cy - m.y) <= r) {
          found = i;
          for (std::size_t j = k + 1; j < ids.size(); ++j) ids[keep++] = ids[j];
          break;
        }
      }
      ids.resize(keep);
      return found >= 0;
    };
    const std::int64_t x0 = MarkIndex::cellOf(cx - r), x1 = MarkIndex::cellOf(cx + r);
    const std::int64_t y0 = MarkIndex::cellOf(cy - r), y1 = MarkIndex::cellOf(cy + r);
    const double span = (static_cast<double>(x1 - x0) + 1) * (static_cast<double>(y1 - y0) + 1);
    if (span > static_cast<double>(cells_.size())) {  // a disc wider than what is left: every cell
      for (auto it = cells_.begin(); it != cells_.end();) {
        const bool hit = scan(it->second);
        if (it->second.ids.empty()) it = cells_.erase(it);
        else ++it;
        if (hit) return found;
      }
      return -1;
    }
    for (std::int64_t ix = x0; ix <= x1; ++ix)
      for (std::int64_t iy = y0; iy <= y1; ++iy) {
        const auto it = cells_.find(MarkIndex::key(ix, iy));
        if (it == cells_.end()) continue;
        const bool hit = scan(it->second);
        if (it->second.ids.empty()) cells_.erase(it);
        if (hit) return found;
      }
    return -1;
  }

  // fn(i) for every mark still to be passed in a grid cell whose box may hold a point p
  // with dir . p < c (the half-plane behind a line, any direction), and every one with a
  // non-finite position; fn returns true to retire the mark. A cell's list drops the marks
  // retired here or by visitBelow when it is next looked at.
  template <class Fn>
  void visitHalfPlane(double dir_x, double dir_y, double c, Fn fn) {
    for (auto it = cells_.begin(); it != cells_.end();) {
      Cell& cell = it->second;
      const double x0 = static_cast<double>(cell.ix) * MarkIndex::kCell, x1 = x0 + MarkIndex::kCell;
      const double y0 = static_cast<double>(cell.iy) * MarkIndex::kCell, y1 = y0 + MarkIndex::kCell;
      const double lo = std::min(dir_x * x0, dir_x * x1) + std::min(dir_y * y0, dir_y * y1);
      const bool edge = std::abs(cell.ix) >= 2147483000 || std::abs(cell.iy) >= 2147483000;  // clamped: unbounded box
      if (edge || lo < c + 1e-9 * (1 + std::abs(c))) {
        auto& ids = cell.ids;
        ids.erase(std::remove_if(ids.begin(), ids.end(), [&](int i) { return fn(i); }), ids.end());
      }
      if (cell.ids.empty()) it = cells_.erase(it);
      else ++it;
    }
    for (std::size_t k = 0; k < odd_.size();) {
      if (fn(odd_[k])) odd_.erase(odd_.begin() + static_cast<std::ptrdiff_t>(k));
      else ++k;
    }
  }

  // fn(i) for every mark still to be passed with x < x_max (all of them for x_max = +inf)
  // and every one with a non-finite position; fn returns true to retire the mark.
  template <class Fn>
  void visitBelow(double x_max, Fn fn) {
    for (auto it = live_.begin(); it != live_.end() && !(it->first >= x_max);) {
      if (fn(it->second)) it = live_.erase(it);
      else ++it;
    }
    for (std::size_t k = 0; k < odd_.size();) {
      if (fn(odd_[k])) odd_.erase(odd_.begin() + static_cast<std::ptrdiff_t>(k));
      else ++k;
    }
  }

 private:
  struct Cell {
    std::int64_t ix = 0, iy = 0;
    std::vector<int> ids;
  };
  std::set<std::pair<double, int>> live_;  // (x, index), ascending x
  std::unordered_map<std::uint64_t, Cell> cells_;  // the same marks by grid cell (any heading)
  std::vector<int> odd_;
  std::size_t count_ = 0;
  std::string last_id_;
  double max_abs_y_ = 0;
};

}  // namespace crawlsim
