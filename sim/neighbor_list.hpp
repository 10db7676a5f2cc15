// Verlet neighbour list over a cell grid. Half list (j > i), stored as CSR,
// with the tangential contact history beside each entry; the history is carried
// over when the list is rebuilt. Rebuilt only when some particle has moved more
// than half the skin since the last build, so contact detection is O(N).
#pragma once
#include <string>
#include <vector>

#include "common/state_archive.hpp"
#include "common/vec3.hpp"
#include "sim/particles.hpp"
#include "sim/thread_team.hpp"

namespace sim {

using common::StateArchive;
using common::Vec3;

// The skin of every run that does not set its own: a fraction of the largest
// grain diameter in the run (for a pour, the largest to come). Pairs within
// ri + rj + skin are listed, and the list is rebuilt once a grain has moved
// half a skin.
constexpr double kSkinFraction = 0.1;
inline double automatic_skin(double largest_diameter) { return kSkinFraction * largest_diameter; }

class NeighborList {
 public:
  std::vector<int> offset;    // row i is [offset[i], offset[i+1])
  std::vector<int> neighbor;  // j of each entry
  std::vector<int> row;       // i of each entry (so a contact loop can run flat over the entries)
  std::vector<double> shear_x, shear_y, shear_z;  // tangential spring per entry
  std::vector<char> touching;  // in contact at the last force evaluation (decides what a rebuild keeps)
  // Normal force of the pair when both grains were last awake (sleeping grains
  // wake when it changes beyond a threshold); carried like the history.
  std::vector<double> normal_ref;

  // Builds the list for all pairs with |xi - xj| < ri + rj + skin. With a mask,
  // only grains with include[i] != 0 take part (their rows; others get none).
  // The rows are cut among `threads` threads of `team`; the list is the same for any.
  void build(const ParticleArrays& p, double skin, ThreadTeam& team, int threads, const char* include = nullptr);
  void build(const ParticleArrays& p, double skin, int threads, const char* include = nullptr) {
    ThreadTeam team;
    build(p, skin, team, threads, include);
  }
  std::size_t pairs() const { return neighbor.size(); }
  // The grains were renumbered (grain i is now new_of_old[i]): rewrites the
  // pairs in contact, with their history, in the new numbering, so that the
  // next build() carries them over. Only build() may follow.
  void renumber(const std::vector<int>& new_of_old);
  // Forgets the history (spring and reference force) of every pair not in
  // contact at the last force evaluation, as a build does, without building.
  void forget_separated();
  // The one rule of build(), renumber() and forget_separated(): only pairs
  // in contact at the last force evaluation keep their history (LIGGGHTS: the
  // contact flag, at x(n)).
  static bool keeps_history(char touching_flag) { return touching_flag != 0; }
  // True if a grain of the list (at its current position, moved at most
  // `moved` since the build) lies within r + r_j + extra of the point c:
  // a query of the build's cell grid, O(1) per call. With a mask, only grains
  // with listed[j] != 0 count (a grain may have left the list since).
  bool any_within(const ParticleArrays& p, const Vec3& c, double r, double extra, double moved,
                  const char* listed = nullptr) const;
  // The list, its contact history and the build's cell grid (for a restart).
  void save(StateArchive& a, const std::string& prefix) const;
  void load(const StateArchive& a, const std::string& prefix);

 private:
  void make_grid(const ParticleArrays& p, double skin, const char* include);
  int find_row(const ParticleArrays& p, double skin, int i, std::vector<int>& out) const;
  void carry_history(int begin, int end);
  // Previous list, kept to carry contact history across rebuilds.
  std::vector<int> old_offset_, old_neighbor_;
  std::vector<double> old_sx_, old_sy_, old_sz_;
  std::vector<char> old_touching_;
  std::vector<double> old_nref_;
  // Cell grid (counting sort of particle indices by cell).
  std::vector<int> cell_of_, cell_start_, cell_items_;
  double lo_[3] = {0, 0, 0}, cell_ = 1.0, rmax_ = 0.0;
  int dim_[3] = {0, 0, 0};
  std::vector<std::vector<int>> thread_j_;
  std::vector<int> row_count_;
};

// All pairs within the cutoff by brute force, for testing the list.
std::vector<std::pair<int, int>> brute_force_pairs(const ParticleArrays& p, double skin);

}  // namespace sim
