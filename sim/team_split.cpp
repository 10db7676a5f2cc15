// How a team of threads splits a force evaluation (see TeamSplit in sim/dem_parts.hpp):
// the rows and grains each block owns, balanced by list entries and wall
// candidates, and the seam rows whose sums go through a buffer.
#include "sim/dem_system.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sim/parallel.hpp"

namespace sim {

// The team's split (see TeamSplit): rows cut where the running count of list
// entries and wall candidates (a candidate weighs as much as kWallWeight
// entries: a gap and, mostly, a contact) reaches t / team of the total, then
// cut again with the seam rows' entries weighed more.
void DemSystem::split_team(int team) {
  constexpr int kWallWeight = 4;
  const int rows = static_cast<int>(list_.offset.size()) - 1;
  TeamSplit& s = threads_.split;
  s.team = team;
  s.own.assign(team + 1, 0);
  s.band.assign(team, 0);
  s.reach.assign(team, 0);
  std::vector<std::int64_t>& cost = s.cost;  // kept: no allocation at each list build
  cost.assign(rows + 1, 0);
  for (int i = 0; i < rows; ++i) cost[i + 1] = list_.offset[i + 1] - list_.offset[i];
  for (const WallGrains& wg : wall_grains_)
    for (int i : wg.candidates)
      if (i < rows) cost[i + 1] += kWallWeight;
  auto cut = [&] {
    for (int t = 1; t < team; ++t) {
      const std::int64_t target = cost[rows] * t / team;
      const int at = static_cast<int>(std::lower_bound(cost.begin(), cost.end(), target) - cost.begin());
      s.own[t] = std::max(s.own[t - 1], std::min(rows, at));
    }
    s.own[team] = rows;
  };
  auto find_seams = [&] {
    for (int t = 0; t < team; ++t) {
      const int e = s.own[t + 1];
      s.band[t] = s.reach[t] = e;
      if (t + 1 == team) break;  // the last thread's rows reach no later grain
      for (int i = s.own[t]; i < e; ++i) {
        for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
          const int j = list_.neighbor[k];
          if (j < e) continue;
          s.band[t] = std::min(s.band[t], i);
          s.reach[t] = std::max(s.reach[t], j + 1);
        }
      }
    }
  };
  for (int i = 0; i < rows; ++i) cost[i + 1] += cost[i];
  cut();
  find_seams();
  // The seam rows cost more per entry: their sums go to the buffer one
  // double at a time, and their partners' rows come from the other core.
  // Cut again with each of their entries weighed as 1 + kSeamWeight (2 was
  // measured: on step 4 of the reference case the two threads' waits at the
  // team's barrier came out about even).
  constexpr int kSeamWeight = 2;
  if (team > 1) {
    for (int i = rows; i > 0; --i) cost[i] -= cost[i - 1];  // back to the rows' own costs
    for (int t = 0; t + 1 < team; ++t)
      for (int i = s.band[t]; i < s.own[t + 1]; ++i) cost[i + 1] += kSeamWeight * (list_.offset[i + 1] - list_.offset[i]);
    for (int i = 0; i < rows; ++i) cost[i + 1] += cost[i];
    cut();
    find_seams();
  }
}

void DemSystem::owner_block(int n, int tid, int team, int& b, int& e) const {
  if (team > 1 && threads_.split.team == team && static_cast<int>(threads_.split.own.size()) == team + 1) {
    b = std::min(threads_.split.own[tid], n);
    e = tid + 1 == team ? n : std::min(threads_.split.own[tid + 1], n);  // grains without a row go to the last thread
  } else {
    thread_range(n, tid, team, b, e);
  }
}

}  // namespace sim
