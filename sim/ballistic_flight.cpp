// Ballistic free flight (Shortcuts::ballistic): grains far from everything
// move on their exact parabola outside the neighbour list; here they join the
// list when something comes within a skin, return to flight when isolated,
// and the springs of separated pairs are forgotten as a list build would.
#include "sim/dem_system.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sim {

// With the LIGGGHTS law a separated pair keeps its spring until the next list
// build. Brute force builds the list whenever any grain, falling ones too, has
// moved half a skin; with the poured grains outside the list the builds are
// rarer, and springs would live longer. So the same rule, over the awake and
// the ballistic grains since the last build or forget, forgets the springs of
// the pairs not touching, as that build would have, without building.
void DemSystem::forget_separated_springs() {
  list_.forget_separated();
  flight_.x_at_forget = p_.x; flight_.y_at_forget = p_.y; flight_.z_at_forget = p_.z;
  ++diag_.spring_forgets;
}

// At a list build, an awake grain with no other grain and no wall within a
// skin flies on its parabola again: after a collision in the air or a bounce
// off the bed it would otherwise fall through the list, and its displacement
// would decide the list builds of the whole bed every few tens of steps. It
// touched nothing at the last force evaluation (a partner would be within the
// skin now), so its force was its weight and the flight goes on bit for bit.
// Called after the build's wall candidate lists: a grain on none of them has
// no wall within a skin.
void DemSystem::return_isolated_to_flight() {
  const int n = static_cast<int>(p_.size());
  std::vector<int>& entries = flight_.entries_of_grain;
  entries.assign(n, 0);
  const std::size_t m = list_.pairs();
  for (std::size_t k = 0; k < m; ++k) { ++entries[list_.row[k]]; ++entries[list_.neighbor[k]]; }
  for (const WallGrains& wg : wall_grains_)  // within a skin of a wall (this build's lists)
    for (int i : wg.candidates) ++entries[i];
  constexpr char kAwake = static_cast<char>(GrainState::Awake);
  bool any = false;
  for (int i = 0; i < n; ++i) {
    if (state_[i] != kAwake || !flight_.in_list[i] || entries[i] != 0) continue;
    state_[i] = static_cast<char>(GrainState::Ballistic);
    flight_.in_list[i] = 0;
    sleep_.quiet_time[i] = 0.0;
    flight_.grains.push_back(i);
    any = true;
  }
  if (any) std::sort(flight_.grains.begin(), flight_.grains.end());
}

// A ballistic grain joins the DEM (the list is rebuilt this step) when it comes
// within one skin of a listed grain or a wall, or when another ballistic grain
// within a skin is on course to touch it. Under gravity alone their relative
// motion is a straight line: receding pairs can never touch, and an
// approaching pair touches only if that line passes closer than the sum of the
// radii. (Grains poured in a stream often close in on each other without
// touching: joined high up, they would fall through the list and force a list
// build every few tens of steps.)
void DemSystem::check_ballistic_joins() {
  if (flight_.grains.empty()) return;
  const double skin = settings_.skin ? *settings_.skin : automatic_skin(2.0 * p_.radius[flight_.grains[0]]);
  const std::size_t nb = flight_.grains.size();
  // Pairs on course to touch, each pair tested once, in order of height: a
  // pair further apart in z than the largest cutoff ends the inner loop, so
  // the stream of poured grains costs about one test per grain, not nb^2.
  std::vector<int>& order = flight_.order;  // reused: no allocation in the step
  order.resize(nb);
  double rmax = 0.0;
  for (std::size_t a = 0; a < nb; ++a) { order[a] = static_cast<int>(a); rmax = std::max(rmax, p_.radius[flight_.grains[a]]); }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const double za = p_.z[flight_.grains[a]], zb = p_.z[flight_.grains[b]];
    return za < zb || (za == zb && a < b);
  });
  std::vector<char>& on_course = flight_.on_course;
  on_course.assign(nb, 0);
  const double cut_max = 2.0 * rmax + skin;
  for (std::size_t a = 0; a < nb; ++a) {
    const int i = flight_.grains[order[a]];
    for (std::size_t b = a + 1; b < nb; ++b) {
      const int j = flight_.grains[order[b]];
      const double dz = p_.z[i] - p_.z[j];
      if (!(-dz < cut_max)) break;
      const double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j], cut = p_.radius[i] + p_.radius[j] + skin;
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (!(d2 < cut * cut)) continue;
      const double ux = p_.vx[i] - p_.vx[j], uy = p_.vy[i] - p_.vy[j], uz = p_.vz[i] - p_.vz[j];
      const double approach = dx * ux + dy * uy + dz * uz;
      if (!(approach < 0.0)) continue;
      // Closest distance of the straight relative path, squared; the margin
      // of a tenth of a skin covers the rounding of the two parabolas.
      const double closest2 = d2 - approach * approach / (ux * ux + uy * uy + uz * uz);
      const double touch = p_.radius[i] + p_.radius[j] + 0.1 * skin;
      if (closest2 < touch * touch) on_course[order[a]] = on_course[order[b]] = 1;
    }
  }
  std::vector<int>& keep = flight_.keep;
  keep.clear();
  bool joined = false;
  for (std::size_t a = 0; a < nb; ++a) {
    const int i = flight_.grains[a];
    const Vec3 c = p_.position(i);
    const double ri = p_.radius[i];
    bool near = on_course[a] != 0;
    for (std::size_t w = 0; w < walls_.size() && !near; ++w) near = walls_[w].candidate_gap(c, ri, skin) < skin;
    if (!near && c.z - ri < top_at_build_ + 1.5 * skin) near = list_.any_within(p_, c, ri, skin, 0.5 * skin, flight_.in_list.data());
    if (near) {
      state_[i] = static_cast<char>(GrainState::Awake);
      flight_.in_list[i] = 1;
      joined = true;
    } else {
      keep.push_back(i);
    }
  }
  flight_.grains.swap(keep);
  if (joined) need_rebuild_ = true;
}

}  // namespace sim
