// Verlet neighbour list over a cell grid. Half list (j > i), stored as CSR,
// with the tangential contact history beside each entry; the history is carried
// over when the list is rebuilt. Rebuilt only when some particle has moved more
// than half the skin since the last build, so contact detection is O(N).
#pragma once
#include <vector>

#include "sim/particles.hpp"
#include "sim/vec3.hpp"

namespace sim {

class NeighborList {
 public:
  std::vector<int> offset;    // row i is [offset[i], offset[i+1])
  std::vector<int> neighbor;  // j of each entry
  std::vector<double> shear_x, shear_y, shear_z;  // tangential spring per entry
  std::vector<char> touching;  // in contact at the last force evaluation (decides what a rebuild keeps)

  // Builds the list for all pairs with |xi - xj| < ri + rj + skin.
  void build(const ParticleArrays& p, double skin, int threads);
  std::size_t pairs() const { return neighbor.size(); }

 private:
  // Previous list, kept to carry contact history across rebuilds.
  std::vector<int> old_offset_, old_neighbor_;
  std::vector<double> old_sx_, old_sy_, old_sz_;
  std::vector<char> old_touching_;
  // Cell grid (counting sort of particle indices by cell).
  std::vector<int> cell_of_, cell_start_, cell_items_;
  std::vector<std::vector<int>> thread_j_;
  std::vector<int> row_count_;
};

// All pairs within the cutoff by brute force, for testing the list.
std::vector<std::pair<int, int>> brute_force_pairs(const ParticleArrays& p, double skin);

}  // namespace sim
