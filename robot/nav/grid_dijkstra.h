// GridDijkstra: Dijkstra's shortest paths over an 8-connected grid of cols x rows cells
// (cell index = row * cols + col), from a set of source cells at value 0. The three grid
// searches of the planner share it: the MPC's cost-to-go (cost_to_go.h), the least travel
// time of a trial (travel_time_bound.h) and the stall recovery's escape path
// (stall_recovery.h); each brings its own edge cost and stopping rule.
//
// `through(i, v, j, diagonal)` is the value cell j would get through cell i of value v (v
// plus the cost of the step from i to its neighbour j; diagonal: the step changes both row
// and column), +infinity where there is no step. (The callback adds v itself so that each
// search's arithmetic, and so its rounding, is the one it always had.) `settled(i, v)`
// is called once per cell when its value v is final, in increasing order of v; returning
// true stops the search there. `value` must hold cols * rows entries at +infinity; `parent`
// (optional, same size, at -1) receives each reached cell's predecessor.
//
// Thread-safety: a pure function of its arguments.
#ifndef FEDEC_ROBOT_NAV_GRID_DIJKSTRA_H_
#define FEDEC_ROBOT_NAV_GRID_DIJKSTRA_H_

#include <functional>
#include <queue>
#include <span>
#include <utility>
#include <vector>

#include "common/base/check.h"

namespace fedec::robot::nav {

template <typename Through, typename Settled>
void GridDijkstra(int cols, int rows, std::span<const int> sources, Through&& through,
                  Settled&& settled, std::vector<double>* value,
                  std::vector<int>* parent = nullptr) {
  CHECK_EQ(value->size(), static_cast<size_t>(cols) * rows);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  for (const int s : sources) {
    (*value)[s] = 0;
    open.push({0.0, s});
  }
  while (!open.empty()) {
    const auto [v, i] = open.top();
    open.pop();
    if (v > (*value)[i]) continue;
    if (settled(i, v)) return;
    const int c = i % cols, r = i / cols;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int nc = c + dc, nr = r + dr;
        if ((dc == 0 && dr == 0) || nc < 0 || nr < 0 || nc >= cols || nr >= rows) continue;
        const int j = nr * cols + nc;
        const double candidate = through(i, v, j, dc != 0 && dr != 0);
        if (candidate < (*value)[j]) {
          (*value)[j] = candidate;
          if (parent) (*parent)[j] = i;
          open.push({(*value)[j], j});
        }
      }
    }
  }
}

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_GRID_DIJKSTRA_H_
