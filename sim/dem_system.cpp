#include "sim/dem_system.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <type_traits>

#include "sim/timestep.hpp"

namespace sim {

using namespace detail;

DemSystem::DemSystem(MaterialTable materials, SimulationSettings settings)
    : materials_(std::move(materials)), settings_(settings) {
  if (!(settings_.timestep > 0.0)) throw std::invalid_argument("time step must be positive");
  // Counts that are unset for "never" (or "always the whole team"), so a given one is positive.
  for (const auto& [name, v] : {std::pair{"energy_check_interval", settings_.energy_check_interval},
                                std::pair{"sort_every", settings_.sort_every},
                                std::pair{"min_grains_per_thread", settings_.min_grains_per_thread}})
    if (v && *v <= 0) throw std::invalid_argument(std::string(name) + " must be positive when given (unset: never)");
  settings_.threads = std::max(1, settings_.threads);
  threads_.workers = settings_.threads;
  last_dt_ = settings_.timestep;
  Shortcuts& sc = settings_.shortcuts;
  if (!sc.max_timestep) sc.max_timestep = settings_.timestep;
}

void DemSystem::wake_all() {
  ++sleep_.epoch;
  for (std::size_t i = 0; i < state_.size(); ++i)
    if (state_[i] == static_cast<char>(GrainState::Asleep)) { state_[i] = static_cast<char>(GrainState::Woken); sleep_.quiet_time[i] = 0.0; }
}

std::size_t DemSystem::add_particle(const Vec3& pos, const Vec3& vel, const Vec3& omega, double radius,
                                    int material) {
  if (!(radius > 0.0)) throw std::invalid_argument("particle radius must be positive");
  if (material < 0 || material >= materials_.size()) throw std::invalid_argument("unknown particle material");
  for (const Wall& w : walls_)
    if (!materials_.has_pair(material, w.material))
      throw std::invalid_argument("no interaction between the particle's material and wall " + w.name);
  for (int m : p_.material)
    if (!materials_.has_pair(material, m)) throw std::invalid_argument("no interaction between two particle materials");
  const auto id = static_cast<std::int64_t>(p_.size());
  const std::size_t i = p_.add(id, pos, vel, omega, radius, materials_.material(material).density, material);
  for (WallGrains& wg : wall_grains_) wg.shear.emplace_back();
  state_.push_back(static_cast<char>(settings_.shortcuts.ballistic ? GrainState::Ballistic : GrainState::Awake));
  ++sleep_.epoch;
  if (settings_.shortcuts.ballistic) flight_.grains.push_back(static_cast<int>(i));
  sleep_.wake.push_back(0);
  sleep_.quiet_time.push_back(0.0);
  flight_.in_list.push_back(settings_.shortcuts.ballistic ? 0 : 1);
  hertz_coefficient_ = 0.0;  // recomputed for the new grain kinds
  const double m = p_.mass[i];  // a source: the new grain's energy
  energy_.add(0.5 * m * dot(vel, vel) + 0.5 * dot(omega, omega) / p_.inv_inertia[i] - m * dot(settings_.gravity, pos));
  if (!settings_.shortcuts.ballistic) {
    invalidate_neighbors();
  } else {
    // A ballistic grain joins the list through check_ballistic_joins(); until
    // then its force is its weight and the list needs no rebuild.
    const Vec3 g = settings_.gravity;
    p_.fx[i] = p_.mass[i] * g.x; p_.fy[i] = p_.mass[i] * g.y; p_.fz[i] = p_.mass[i] * g.z;
    p_.tx[i] = p_.ty[i] = p_.tz[i] = 0.0;
    if (x_at_build_.size() + 1 == p_.size()) {
      x_at_build_.push_back(pos.x); y_at_build_.push_back(pos.y); z_at_build_.push_back(pos.z);
      flight_.x_at_forget.push_back(pos.x); flight_.y_at_forget.push_back(pos.y); flight_.z_at_forget.push_back(pos.z);
    } else {
      need_rebuild_ = true;
    }
  }
  return i;
}

std::size_t DemSystem::add_wall(const Wall& wall) {
  for (int m : p_.material)
    if (!materials_.has_pair(m, wall.material)) throw std::invalid_argument("no interaction for wall " + wall.name);
  walls_.push_back(wall);
  wall_grains_.emplace_back();
  wall_grains_.back().shear.resize(p_.size());
  invalidate_neighbors();
  return walls_.size() - 1;
}

void DemSystem::size_packed_rows() {
  const std::size_t n = p_.size();
  packed_rows_.resize_doubles(static_cast<std::size_t>(detail::kRecord) * n);
  packed_sums_.resize_doubles(static_cast<std::size_t>(detail::kSumRecord) * n);
}

// All listed pairs are of one kind when every grain has one material (the
// usual bed): the contact kernel then skips the per-pair table lookup.
void DemSystem::note_one_material() {
  const std::size_t n = p_.size();
  one_material_ = n > 0 ? p_.material[0] : -1;
  for (std::size_t i = 1; i < n && one_material_ >= 0; ++i)
    if (p_.material[i] != one_material_) one_material_ = -1;
}

void DemSystem::rebuild_neighbors() {
  ++sleep_.epoch;  // new rows (and the grains may be renumbered)
  if (!settings_.skin && p_.size() > 0) {
    // Fixed once, from the grains of the first build (an empty system has
    // no pairs whatever the skin, so it waits for grains).
    double rmax = 0.0;
    for (double r : p_.radius) rmax = std::max(rmax, r);
    settings_.skin = automatic_skin(2.0 * rmax);
  }
  if (settings_.sort_every && diag_.neighbor_rebuilds % *settings_.sort_every == 0) sort_grains_by_cell();
  const bool mask = settings_.shortcuts.ballistic;
  try {
    list_.build(p_, settings_.skin.value_or(0.0), threads_.team, workers(), mask ? flight_.in_list.data() : nullptr);
    note_one_material();
  } catch (const std::runtime_error& e) {
    throw SimulationError(std::string(e.what()) + " at t = " + std::to_string(time_) + " s");
  }
  const std::size_t n = p_.size();
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    auto& cand = wall_grains_[w].candidates;
    cand.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if ((!mask || flight_.in_list[i]) &&
          walls_[w].candidate_gap(p_.position(i), p_.radius[i], *settings_.skin) < *settings_.skin) {
        cand.push_back(static_cast<int>(i));
      } else {
        wall_grains_[w].shear[i] = Vec3{};  // cannot touch before the next rebuild
      }
    }
    wall_grains_[w].hits.assign(cand.size(), WallHit{});
  }
  // After the wall candidates: a grain on none of their lists is far from
  // every wall, and a grain it returns to flight is on none of them.
  if (mask) return_isolated_to_flight();
  top_at_build_ = -1e300;
  for (std::size_t i = 0; i < n; ++i)
    if (!mask || flight_.in_list[i]) top_at_build_ = std::max(top_at_build_, p_.z[i] + p_.radius[i]);
  x_at_build_ = p_.x; y_at_build_ = p_.y; z_at_build_ = p_.z;
  if (mask) { flight_.x_at_forget = p_.x; flight_.y_at_forget = p_.y; flight_.z_at_forget = p_.z; }
  need_rebuild_ = false;
  threads_.split.team = 0;  // made again from this list at the next force evaluation
  ++diag_.neighbor_rebuilds;
  diag_.neighbor_pairs = list_.pairs();
}

// The next step's length: the hard bound, or less when the stiffest current
// contact or the fastest grain (a coming impact) needs it.
double DemSystem::choose_timestep() {
  const Shortcuts& sc = settings_.shortcuts;
  if (!sc.adaptive_timestep) return settings_.timestep;
  if (hertz_coefficient_ <= 0.0) {
    // Stiffest pair among the grain kinds present (and the walls), at 1 m/s.
    hertz_coefficient_ = 1e300;
    std::vector<std::pair<int, double>> kinds;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      bool seen = false;
      for (auto& k : kinds)
        if (k.first == p_.material[i]) { k.second = std::min(k.second, p_.radius[i]); seen = true; }
      if (!seen) kinds.emplace_back(p_.material[i], p_.radius[i]);
    }
    for (const auto& a : kinds) {
      const double ma = materials_.material(a.first).density * 4.0 / 3.0 * M_PI * a.second * a.second * a.second;
      for (const auto& b : kinds) {
        const double mb = materials_.material(b.first).density * 4.0 / 3.0 * M_PI * b.second * b.second * b.second;
        hertz_coefficient_ = std::min(hertz_coefficient_, hertz_contact_time(materials_.pair(a.first, b.first).effective_youngs,
                                                                             a.second * b.second / (a.second + b.second),
                                                                             ma * mb / (ma + mb), 1.0));
      }
      for (const Wall& w : walls_)
        hertz_coefficient_ = std::min(hertz_coefficient_,
                                      hertz_contact_time(materials_.pair(a.first, w.material).effective_youngs, a.second, ma, 1.0));
    }
  }
  double dt = *sc.max_timestep;
  if (omega2_max_ > 0.0) dt = std::min(dt, sc.oscillation_fraction / std::sqrt(omega2_max_));
  const double v = 2.0 * diag_.max_speed;  // closing speed of two grains at most
  if (v > 0.0 && hertz_coefficient_ < 1e300) dt = std::min(dt, sc.hertz_fraction * hertz_coefficient_ * std::pow(v, -0.2));
  return dt;
}

}  // namespace sim
