// The grain state arrays as one set: renumbering in cell order, and the
// complete dynamic state saved and loaded for a bit-for-bit restart.
#include "sim/dem_system.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

namespace sim {

namespace {

// Every per-grain array by name (P is ParticleArrays or const ParticleArrays).
template <class P, class F>
void for_each_grain_array(P& p, F&& f) {
  f("x", p.x); f("y", p.y); f("z", p.z);
  f("vx", p.vx); f("vy", p.vy); f("vz", p.vz);
  f("wx", p.wx); f("wy", p.wy); f("wz", p.wz);
  f("fx", p.fx); f("fy", p.fy); f("fz", p.fz);
  f("tx", p.tx); f("ty", p.ty); f("tz", p.tz);
  f("radius", p.radius); f("mass", p.mass); f("inv_mass", p.inv_mass); f("inv_inertia", p.inv_inertia);
  f("material", p.material); f("id", p.id);
}

}  // namespace

// The per-grain and per-build arrays of the dynamic state, by name, for both
// save_state and load_state (one list, so the two cannot drift apart).
template <class Self, class F>
void DemSystem::visit_state_arrays(Self& self, F&& f) {
  f("x_at_build", self.x_at_build_);
  f("y_at_build", self.y_at_build_);
  f("z_at_build", self.z_at_build_);
  f("grain_state", self.state_);
  f("wake", self.sleep_.wake);
  f("quiet_time", self.sleep_.quiet_time);
  f("ballistic", self.flight_.grains);
  f("in_list", self.flight_.in_list);
  f("x_at_forget", self.flight_.x_at_forget);
  f("y_at_forget", self.flight_.y_at_forget);
  f("z_at_forget", self.flight_.z_at_forget);
}

// Renumbers the grains in the order of their cells (a stable counting sort), so
// that a grain's neighbours lie close to it in every array. Runs just before a
// list build: the contact history moves with the grains (NeighborList::renumber),
// the wall candidates and hits are rebuilt anyway.
void DemSystem::sort_grains_by_cell() {
  const int n = static_cast<int>(p_.size());
  if (n < 2) return;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, rmax = 0.0;
  for (int i = 0; i < n; ++i) {
    const double c[3] = {p_.x[i], p_.y[i], p_.z[i]};
    for (int a = 0; a < 3; ++a) { lo[a] = std::min(lo[a], c[a]); hi[a] = std::max(hi[a], c[a]); }
    rmax = std::max(rmax, p_.radius[i]);
  }
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a])) return;  // the list build reports it
  const double cell = 2.0 * rmax + settings_.skin.value_or(automatic_skin(2.0 * rmax));
  long dim[3];
  for (int a = 0; a < 3; ++a) dim[a] = std::min(1L << 20, static_cast<long>((hi[a] - lo[a]) / cell) + 1);
  const long cells = dim[0] * dim[1] * dim[2];
  if (cells > 64L * n + 1024) return;  // a sparse scene: nothing to gain
  std::vector<int> key(n), start(cells + 1, 0);
  for (int i = 0; i < n; ++i) {
    const double c[3] = {p_.x[i], p_.y[i], p_.z[i]};
    long ix[3];
    for (int a = 0; a < 3; ++a) ix[a] = std::min(dim[a] - 1, static_cast<long>((c[a] - lo[a]) / cell));
    key[i] = static_cast<int>((ix[2] * dim[1] + ix[1]) * dim[0] + ix[0]);
    ++start[key[i] + 1];
  }
  for (long c = 0; c < cells; ++c) start[c + 1] += start[c];
  std::vector<int> old_of_new(n), new_of_old(n);
  for (int i = 0; i < n; ++i) {
    const int k = start[key[i]]++;
    old_of_new[k] = i;
    new_of_old[i] = k;
  }
  bool identity = true;
  for (int i = 0; i < n && identity; ++i) identity = new_of_old[i] == i;
  if (identity) return;
  // In place (through a copy): the step holds pointers into these arrays.
  auto permute = [&](auto& v) {
    if (v.size() != static_cast<std::size_t>(n)) return;
    const auto old = v;
    for (int k = 0; k < n; ++k) v[k] = old[old_of_new[k]];
  };
  for_each_grain_array(p_, [&](const char*, auto& v) { permute(v); });
  visit_state_arrays(*this, [&](const char* name, auto& v) {
    if (std::strcmp(name, "ballistic") != 0) permute(v);  // indices, remapped below
  });
  for (WallGrains& wg : wall_grains_) permute(wg.shear);
  for (int& b : flight_.grains) b = new_of_old[b];
  std::sort(flight_.grains.begin(), flight_.grains.end());
  list_.renumber(new_of_old);
  need_rebuild_ = true;
  rows_packed_ = false;  // packed in the old order
}

void DemSystem::save_state(StateArchive& a, const std::string& pre) const {
  for_each_grain_array(p_, [&](const char* name, const auto& v) { a.put(pre + "grains/" + name, v); });
  a.put_value(pre + "walls", static_cast<std::int64_t>(walls_.size()));
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const std::string q = pre + "wall_" + std::to_string(w) + "/";
    const WallTally& t = walls_[w].tally;
    a.put(q + "tally_force_torque", std::vector<Vec3>{t.force, t.torque});
    a.put_value(q + "tally_contacts", static_cast<std::int32_t>(t.contacts));
    a.put(q + "tally_bin_force", t.bin_force);
    a.put(q + "tally_bin_normal_force", t.bin_normal_force);
    a.put(q + "candidates", wall_grains_[w].candidates);
    a.put(q + "shear", wall_grains_[w].shear);
    a.put(q + "hits", wall_grains_[w].hits);
  }
  list_.save(a, pre + "neighbors/");
  visit_state_arrays(*this, [&](const char* name, const auto& v) { a.put(pre + name, v); });
  a.put(pre + "scalars",
        std::vector<double>{top_at_build_, hertz_coefficient_, omega2_max_, last_dt_, time_, settings_.skin.value_or(0.0), sleep_.wake_floor});  // 0: no skin fixed yet
  a.put_value(pre + "steps", static_cast<std::int64_t>(steps_));
  a.put(pre + "flags", std::vector<char>{static_cast<char>(need_rebuild_), static_cast<char>(forces_valid_)});
  a.put_value(pre + "diagnostics", diag_);
}

void DemSystem::load_state(const StateArchive& a, const std::string& pre) {
  ++sleep_.epoch;
  for_each_grain_array(p_, [&](const char* name, auto& v) { a.get(pre + "grains/" + name, v); });
  const std::size_t n = p_.x.size();
  for_each_grain_array(p_, [&](const char* name, const auto& v) {
    if (v.size() != n) throw std::runtime_error(std::string("checkpoint: grain array '") + name + "' has the wrong length");
  });
  if (a.get_value<std::int64_t>(pre + "walls") != static_cast<std::int64_t>(walls_.size()))
    throw std::runtime_error("checkpoint: the scene has a different number of walls");
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const std::string q = pre + "wall_" + std::to_string(w) + "/";
    WallTally& t = walls_[w].tally;
    std::vector<Vec3> ft;
    a.get(q + "tally_force_torque", ft);
    if (ft.size() != 2) throw std::runtime_error("checkpoint: wall tally has the wrong shape");
    t.force = ft[0];
    t.torque = ft[1];
    t.contacts = a.get_value<std::int32_t>(q + "tally_contacts");
    a.get(q + "tally_bin_force", t.bin_force);
    a.get(q + "tally_bin_normal_force", t.bin_normal_force);
    a.get(q + "candidates", wall_grains_[w].candidates);
    a.get(q + "shear", wall_grains_[w].shear);
    a.get(q + "hits", wall_grains_[w].hits);
    if (wall_grains_[w].shear.size() != n || wall_grains_[w].hits.size() != wall_grains_[w].candidates.size())
      throw std::runtime_error("checkpoint: wall contact history is inconsistent");
  }
  list_.load(a, pre + "neighbors/");
  threads_.split.team = 0;  // made again from the loaded list
  note_one_material();
  visit_state_arrays(*this, [&](const char* name, auto& v) { a.get(pre + name, v); });
  if (state_.size() != n || sleep_.wake.size() != n || sleep_.quiet_time.size() != n || flight_.in_list.size() != n)
    throw std::runtime_error("checkpoint: grain states are inconsistent");
  std::vector<double> sc;
  a.get(pre + "scalars", sc);
  if (sc.size() != 7) throw std::runtime_error("checkpoint: DEM scalars have the wrong shape");
  top_at_build_ = sc[0]; hertz_coefficient_ = sc[1]; omega2_max_ = sc[2]; last_dt_ = sc[3]; time_ = sc[4];
  settings_.skin = sc[5] > 0.0 ? std::optional<double>(sc[5]) : std::nullopt;
  sleep_.wake_floor = sc[6];
  steps_ = a.get_value<std::int64_t>(pre + "steps");
  std::vector<char> flags;
  a.get(pre + "flags", flags);
  if (flags.size() != 2) throw std::runtime_error("checkpoint: DEM flags have the wrong shape");
  need_rebuild_ = flags[0] != 0;
  forces_valid_ = flags[1] != 0;
  a.get_value(pre + "diagnostics", diag_);
}

}  // namespace sim
