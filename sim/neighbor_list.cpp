#include "sim/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/parallel.hpp"

namespace sim {

void NeighborList::build(const ParticleArrays& p, double skin, ThreadTeam& threads_team, int threads, const char* include) {
  const int n = static_cast<int>(p.size());
  old_offset_.swap(offset);
  old_neighbor_.swap(neighbor);
  old_sx_.swap(shear_x); old_sy_.swap(shear_y); old_sz_.swap(shear_z);
  old_touching_.swap(touching);
  old_nref_.swap(normal_ref);
  offset.assign(n + 1, 0);
  if (n == 0) { neighbor.clear(); row.clear(); shear_x.clear(); shear_y.clear(); shear_z.clear(); touching.clear(); normal_ref.clear(); return; }
  make_grid(p, skin, include);
  const int nt = std::max(1, threads);
  thread_j_.resize(nt);
  row_count_.assign(n, 0);
  threads_team.run(nt, [&](int tid, int team) {
    int begin, end;
    thread_range(n, tid, team, begin, end);
    std::vector<int>& out = thread_j_[tid];
    out.clear();
    for (int i = begin; i < end; ++i) row_count_[i] = find_row(p, skin, i, out);
    threads_team.barrier();
    if (tid == 0) {
      for (int i = 0; i < n; ++i) offset[i + 1] = offset[i] + row_count_[i];
      neighbor.resize(offset[n]);
      row.resize(offset[n]);
      shear_x.assign(offset[n], 0.0); shear_y.assign(offset[n], 0.0); shear_z.assign(offset[n], 0.0);
      touching.assign(offset[n], 0);
      normal_ref.assign(offset[n], 0.0);
    }
    threads_team.barrier();
    // Each thread copies its rows (contiguous) and carries the history over.
    std::copy(out.begin(), out.end(), neighbor.begin() + offset[begin]);
    for (int i = begin; i < end; ++i) std::fill(row.begin() + offset[i], row.begin() + offset[i + 1], i);
    carry_history(begin, end);
  });
}

// The cell grid over the included grains' bounding box: cells at least one
// cutoff wide, the grains sorted into them (a counting sort).
void NeighborList::make_grid(const ParticleArrays& p, double skin, const char* include) {
  const int n = static_cast<int>(p.size());
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  double rmax = 0.0;
  auto in = [&](int i) { return include == nullptr || include[i] != 0; };
  int members = 0;
  for (int i = 0; i < n; ++i) {
    if (!in(i)) continue;
    ++members;
    const double c[3] = {p.x[i], p.y[i], p.z[i]};
    for (int a = 0; a < 3; ++a) { lo[a] = std::min(lo[a], c[a]); hi[a] = std::max(hi[a], c[a]); }
    rmax = std::max(rmax, p.radius[i]);
  }
  if (members == 0)
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = 0.0;
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a]))
      throw std::runtime_error("neighbour list: a particle position is not finite (blow-up)");
  double h = 2.0 * rmax + skin;
  int dim[3];
  // Cap the cell count (a stray far-away grain must not explode the grid);
  // the arithmetic is in double so that no cast overflows.
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) total *= std::floor((hi[a] - lo[a]) / h) + 1.0;
    if (total <= 8.0 * n + 4096.0) break;
    h *= 1.5;
  }
  for (int a = 0; a < 3; ++a) dim[a] = static_cast<int>(std::floor((hi[a] - lo[a]) / h)) + 1;
  const int ncell = dim[0] * dim[1] * dim[2];
  for (int a = 0; a < 3; ++a) { lo_[a] = lo[a]; dim_[a] = dim[a]; }
  cell_ = h;
  rmax_ = rmax;
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  auto cell_coord = [&](double v, int a) {
    return std::min(dim[a] - 1, static_cast<int>((v - lo[a]) / h));
  };
  for (int i = 0; i < n; ++i) {
    if (!in(i)) { cell_of_[i] = -1; continue; }
    const int c = (cell_coord(p.z[i], 2) * dim[1] + cell_coord(p.y[i], 1)) * dim[0] + cell_coord(p.x[i], 0);
    cell_of_[i] = c;
    ++cell_start_[c + 1];
  }
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i)
    if (cell_of_[i] >= 0) cell_items_[fill[cell_of_[i]]++] = i;
}

// Row i: the grains j > i of the 27 cells around i's within the cutoff,
// appended to out; returns their count.
int NeighborList::find_row(const ParticleArrays& p, double skin, int i, std::vector<int>& out) const {
  const int c = cell_of_[i];
  if (c < 0) return 0;
  const int* dim = dim_;
  const int cx = c % dim[0], cy = (c / dim[0]) % dim[1], cz = c / (dim[0] * dim[1]);
  const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i];
  int count = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    const int z = cz + dz;
    if (z < 0 || z >= dim[2]) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      const int y = cy + dy;
      if (y < 0 || y >= dim[1]) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = cx + dx;
        if (x < 0 || x >= dim[0]) continue;
        const int cell = (z * dim[1] + y) * dim[0] + x;
        // A cell's items are in ascending order, so those above i are its
        // tail: found from the end, a cell of lower indices only (most of the
        // lower half of the stencil, once the grains are sorted by cell)
        // costs one comparison.
        const int cb = cell_start_[cell], ce = cell_start_[cell + 1];
        int k0 = ce;
        while (k0 > cb && cell_items_[k0 - 1] > i) --k0;
        for (int k = k0; k < ce; ++k) {
          const int j = cell_items_[k];
          const double ddx = xi - p.x[j], ddy = yi - p.y[j], ddz = zi - p.z[j];
          const double cut = ri + p.radius[j] + skin;
          if (ddx * ddx + ddy * ddy + ddz * ddz < cut * cut) { out.push_back(j); ++count; }
        }
      }
    }
  }
  return count;
}

// Rows [begin, end): the pairs of the old list that keep their history
// (keeps_history) give it to the same pairs in the new one.
void NeighborList::carry_history(int begin, int end) {
  const int old_n = old_offset_.empty() ? 0 : static_cast<int>(old_offset_.size()) - 1;
  for (int i = begin; i < end; ++i) {
    if (i >= old_n) continue;
    const int ob = old_offset_[i], oe = old_offset_[i + 1];
    if (ob == oe) continue;
    for (int k = offset[i]; k < offset[i + 1]; ++k) {
      const int j = neighbor[k];
      for (int q = ob; q < oe; ++q) {
        if (old_neighbor_[q] == j) {
          if (!keeps_history(old_touching_[q])) break;
          touching[k] = 1;
          shear_x[k] = old_sx_[q]; shear_y[k] = old_sy_[q]; shear_z[k] = old_sz_[q];
          normal_ref[k] = old_nref_[q];
          break;
        }
      }
    }
  }
}

void NeighborList::renumber(const std::vector<int>& nw) {
  const int rows = offset.empty() ? 0 : static_cast<int>(offset.size()) - 1;
  const int n = static_cast<int>(nw.size());
  std::vector<int> off(n + 1, 0);
  for (int i = 0; i < rows; ++i)
    for (int k = offset[i]; k < offset[i + 1]; ++k)
      if (touching[k]) ++off[std::min(nw[i], nw[neighbor[k]]) + 1];
  for (int i = 0; i < n; ++i) off[i + 1] += off[i];
  const int m = off[n];
  std::vector<int> nb(m), fill(off.begin(), off.end() - 1);
  std::vector<double> sx(m), sy(m), sz(m), nref(m);
  for (int i = 0; i < rows; ++i)
    for (int k = offset[i]; k < offset[i + 1]; ++k) {
      if (!keeps_history(touching[k])) continue;
      const int a = nw[i], b = nw[neighbor[k]];
      // The spring is i's displacement relative to j: swapping the pair's
      // order flips it; the normal force is the same either way.
      const double sign = a < b ? 1.0 : -1.0;
      const int q = fill[std::min(a, b)]++;
      nb[q] = std::max(a, b);
      sx[q] = sign * shear_x[k]; sy[q] = sign * shear_y[k]; sz[q] = sign * shear_z[k];
      nref[q] = normal_ref[k];
    }
  offset.swap(off);
  neighbor.swap(nb);
  shear_x.swap(sx); shear_y.swap(sy); shear_z.swap(sz);
  normal_ref.swap(nref);
  touching.assign(m, 1);
}

void NeighborList::forget_separated() {
  const std::size_t m = pairs();
  for (std::size_t k = 0; k < m; ++k) {
    if (keeps_history(touching[k])) continue;
    shear_x[k] = shear_y[k] = shear_z[k] = 0.0;
    normal_ref[k] = 0.0;
  }
}

bool NeighborList::any_within(const ParticleArrays& p, const Vec3& c, double r, double extra, double moved,
                              const char* listed) const {
  if (cell_start_.empty() || cell_items_.empty()) return false;
  const double reach = r + rmax_ + extra + moved;
  const double cc[3] = {c.x, c.y, c.z};
  int from[3], to[3];
  for (int a = 0; a < 3; ++a) {
    const double u0 = (cc[a] - reach - lo_[a]) / cell_, u1 = (cc[a] + reach - lo_[a]) / cell_;
    if (u1 < 0.0 || u0 >= dim_[a]) return false;  // beyond the grid: nothing that close
    from[a] = std::max(0, static_cast<int>(std::floor(u0)));
    to[a] = std::min(dim_[a] - 1, static_cast<int>(std::floor(u1)));
  }
  for (int z = from[2]; z <= to[2]; ++z)
    for (int y = from[1]; y <= to[1]; ++y)
      for (int x = from[0]; x <= to[0]; ++x) {
        const int cell = (z * dim_[1] + y) * dim_[0] + x;
        for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
          const int j = cell_items_[k];
          if (listed && !listed[j]) continue;
          const double dx = c.x - p.x[j], dy = c.y - p.y[j], dz = c.z - p.z[j], cut = r + p.radius[j] + extra;
          if (dx * dx + dy * dy + dz * dz < cut * cut) return true;
        }
      }
  return false;
}

std::vector<std::pair<int, int>> brute_force_pairs(const ParticleArrays& p, double skin) {
  std::vector<std::pair<int, int>> out;
  const int n = static_cast<int>(p.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (dx * dx + dy * dy + dz * dz < cut * cut) out.emplace_back(i, j);
    }
  return out;
}

void NeighborList::save(StateArchive& a, const std::string& prefix) const {
  a.put(prefix + "offset", offset);
  a.put(prefix + "neighbor", neighbor);
  a.put(prefix + "shear_x", shear_x);
  a.put(prefix + "shear_y", shear_y);
  a.put(prefix + "shear_z", shear_z);
  a.put(prefix + "touching", touching);
  a.put(prefix + "normal_ref", normal_ref);
  a.put(prefix + "cell_of", cell_of_);
  a.put(prefix + "cell_start", cell_start_);
  a.put(prefix + "cell_items", cell_items_);
  a.put(prefix + "grid", std::vector<double>{lo_[0], lo_[1], lo_[2], cell_, rmax_});
  a.put(prefix + "grid_dim", std::vector<int>{dim_[0], dim_[1], dim_[2]});
}

void NeighborList::load(const StateArchive& a, const std::string& prefix) {
  a.get(prefix + "offset", offset);
  a.get(prefix + "neighbor", neighbor);
  a.get(prefix + "shear_x", shear_x);
  a.get(prefix + "shear_y", shear_y);
  a.get(prefix + "shear_z", shear_z);
  a.get(prefix + "touching", touching);
  a.get(prefix + "normal_ref", normal_ref);
  a.get(prefix + "cell_of", cell_of_);
  a.get(prefix + "cell_start", cell_start_);
  a.get(prefix + "cell_items", cell_items_);
  std::vector<double> g;
  std::vector<int> d;
  a.get(prefix + "grid", g);
  a.get(prefix + "grid_dim", d);
  if (g.size() != 5 || d.size() != 3) throw std::runtime_error("checkpoint: neighbour grid has the wrong shape");
  for (int k = 0; k < 3; ++k) { lo_[k] = g[k]; dim_[k] = d[k]; }
  cell_ = g[3];
  rmax_ = g[4];
  const std::size_t rows = offset.empty() ? 0 : offset.size() - 1;
  if (neighbor.size() != shear_x.size() || neighbor.size() != touching.size() || neighbor.size() != normal_ref.size() ||
      (rows && static_cast<std::size_t>(offset.back()) != neighbor.size()))
    throw std::runtime_error("checkpoint: the neighbour list is inconsistent");
  row.resize(neighbor.size());
  for (std::size_t i = 0; i < rows; ++i) std::fill(row.begin() + offset[i], row.begin() + offset[i + 1], static_cast<int>(i));
}

}  // namespace sim
