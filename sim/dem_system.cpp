#include "sim/dem_system.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#ifdef __AVX2__
#include <immintrin.h>
#endif
#include <sstream>
#include <type_traits>

#include "sim/grain_passes.hpp"
#include "sim/parallel.hpp"
#include "sim/simd4.hpp"
#include "sim/timestep.hpp"

namespace sim {

using namespace detail;

DemSystem::DemSystem(MaterialTable materials, SimulationSettings settings)
    : materials_(std::move(materials)), settings_(settings) {
  if (!(settings_.timestep > 0.0)) throw std::invalid_argument("time step must be positive");
  settings_.threads = std::max(1, settings_.threads);
  workers_ = settings_.threads;
  last_dt_ = settings_.timestep;
  Shortcuts& sc = settings_.shortcuts;
  if (sc.max_timestep <= 0.0) sc.max_timestep = settings_.timestep;
}

void DemSystem::wake_all() {
  ++sleep_epoch_;
  for (std::size_t i = 0; i < state_.size(); ++i)
    if (state_[i] == static_cast<char>(GrainState::Asleep)) { state_[i] = static_cast<char>(GrainState::Woken); quiet_time_[i] = 0.0; }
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
  for (auto& s : wall_shear_) s.emplace_back();
  state_.push_back(static_cast<char>(settings_.shortcuts.ballistic ? GrainState::Ballistic : GrainState::Awake));
  ++sleep_epoch_;
  if (settings_.shortcuts.ballistic) ballistic_.push_back(static_cast<int>(i));
  wake_.push_back(0);
  quiet_time_.push_back(0.0);
  in_list_.push_back(settings_.shortcuts.ballistic ? 0 : 1);
  hertz_coefficient_ = 0.0;  // recomputed for the new grain kinds
  if (energy_ref_valid_) {  // a source: the new grain's energy
    const double m = p_.mass[i];
    energy_ref_ += 0.5 * m * dot(vel, vel) + 0.5 * dot(omega, omega) / p_.inv_inertia[i] - m * dot(settings_.gravity, pos);
  }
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
      x_at_forget_.push_back(pos.x); y_at_forget_.push_back(pos.y); z_at_forget_.push_back(pos.z);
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
  wall_shear_.emplace_back(p_.size());
  wall_candidates_.emplace_back();
  wall_hits_.emplace_back();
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
  ++sleep_epoch_;  // new rows (and the grains may be renumbered)
  if (settings_.skin <= 0.0 && p_.size() > 0) {
    // Fixed once, from the grains of the first build (an empty system has
    // no pairs whatever the skin, so it waits for grains).
    double rmax = 0.0;
    for (double r : p_.radius) rmax = std::max(rmax, r);
    settings_.skin = automatic_skin(2.0 * rmax);
  }
  if (settings_.sort_every > 0 && diag_.neighbor_rebuilds % settings_.sort_every == 0) sort_grains_by_cell();
  const bool mask = settings_.shortcuts.ballistic;
  try {
    list_.build(p_, settings_.skin, team_, workers(), mask ? in_list_.data() : nullptr);
    note_one_material();
  } catch (const std::runtime_error& e) {
    throw SimulationError(std::string(e.what()) + " at t = " + std::to_string(time_) + " s");
  }
  const std::size_t n = p_.size();
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    auto& cand = wall_candidates_[w];
    cand.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if ((!mask || in_list_[i]) &&
          walls_[w].candidate_gap(p_.position(i), p_.radius[i], settings_.skin) < settings_.skin) {
        cand.push_back(static_cast<int>(i));
      } else {
        wall_shear_[w][i] = Vec3{};  // cannot touch before the next rebuild
      }
    }
    wall_hits_[w].assign(cand.size(), WallHit{});
  }
  // After the wall candidates: a grain on none of their lists is far from
  // every wall, and a grain it returns to flight is on none of them.
  if (mask) return_isolated_to_flight();
  top_at_build_ = -1e300;
  for (std::size_t i = 0; i < n; ++i)
    if (!mask || in_list_[i]) top_at_build_ = std::max(top_at_build_, p_.z[i] + p_.radius[i]);
  x_at_build_ = p_.x; y_at_build_ = p_.y; z_at_build_ = p_.z;
  if (mask) { x_at_forget_ = p_.x; y_at_forget_ = p_.y; z_at_forget_ = p_.z; }
  need_rebuild_ = false;
  split_.team = 0;  // made again from this list at the next force evaluation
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
  double dt = sc.max_timestep;
  if (omega2_max_ > 0.0) dt = std::min(dt, sc.oscillation_fraction / std::sqrt(omega2_max_));
  const double v = 2.0 * diag_.max_speed;  // closing speed of two grains at most
  if (v > 0.0 && hertz_coefficient_ < 1e300) dt = std::min(dt, sc.hertz_fraction * hertz_coefficient_ * std::pow(v, -0.2));
  return dt;
}

void DemSystem::step() {
  if (settings_.choose_workers) {
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    workers_ = worker_choice_.at_step(now, team_threads());
  }
  if (!forces_valid_) {
    // First evaluation (as LIGGGHTS' setup): forces without advancing history.
    if (need_rebuild_) rebuild_neighbors();
    compute_forces(false);
  }
  const Shortcuts& sc = settings_.shortcuts;
  const int n = static_cast<int>(p_.size());
  const double dt = choose_timestep();
  last_dt_ = dt;
  const double half = 0.5 * dt;
  const int nt = workers();  // the per-grain passes give the same results for any split
  const bool states = sc.sleeping || sc.ballistic;
  char* state = state_.data();
  constexpr char kAwake = kAwakeState, kWoken = kWokenState, kAsleep = kAsleepState;
  // Half kick and drift; the largest displacement since the last list build
  // is found in the same pass (it decides the rebuild).
  const double limit = 0.25 * settings_.skin * settings_.skin;
  const bool have_reference = !need_rebuild_ && x_at_build_.size() == p_.size();
  double moved = 0.0, spring_clock = 1e300;
  const auto owners = [&](int tid, int team, int& b, int& e) { owner_block(n, tid, team, b, e); };
  if (!states) {
    // Brute force: every grain awake; contiguous SIMD loops per thread block
    // (a free function with restrict parameters: a lambda's captured pointers
    // are reloaded after every store and the loop stays scalar).
    KickDriftArrays a{p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                      p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(), p_.fy.data(), p_.fz.data(),
                      p_.tx.data(), p_.ty.data(), p_.tz.data(), p_.inv_mass.data(), p_.inv_inertia.data(),
                      x_at_build_.data(), y_at_build_.data(), z_at_build_.data()};
#ifdef __AVX2__
    if (settings_.four_wide_contacts) {
      size_packed_rows();
      // The packed sums are started at the weight here (see compute_forces),
      // each grain by the thread that owns it in the force split.
      const DriftOutputs o{p_.radius.data(), p_.mass.data(), packed_rows_.data(), packed_rows_.data() + detail::kVelocityRow,
                           packed_rows_.data() + detail::kSpinRow,
                           packed_sums_.data(), packed_sums_.data() + detail::kTorqueRow, settings_.gravity};
      moved = parallel_blocks_max(team_, n, nt, [&](int b, int e) { return kick_drift_pack(a, o, b, e, dt, have_reference); }, owners);
      rows_packed_ = true;
    } else
#endif
    moved = parallel_blocks_max(team_, n, nt, [&](int b, int e) { return kick_drift(a, b, e, dt, have_reference); }, owners);
  } else {
    const bool clock = sc.ballistic && x_at_forget_.size() == p_.size();
    const DriftOutputs* pack = nullptr;
#ifdef __AVX2__
    // As brute force: the rows packed and f started at the weight here.
    DriftOutputs o{};
    if (settings_.four_wide_contacts) {
      size_packed_rows();
      o = DriftOutputs{p_.radius.data(), p_.mass.data(), packed_rows_.data(), packed_rows_.data() + detail::kVelocityRow,
                           packed_rows_.data() + detail::kSpinRow,
                       packed_sums_.data(), packed_sums_.data() + detail::kTorqueRow, settings_.gravity};
      pack = &o;
    }
#endif
    const auto m2 = parallel_blocks_max2(team_, n, nt, [&](int b, int e) {
      return kick_drift_states_block(p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                                     p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(), p_.fy.data(),
                                     p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(), p_.inv_mass.data(),
                                     p_.inv_inertia.data(), x_at_build_.data(), y_at_build_.data(),
                                     z_at_build_.data(), clock ? x_at_forget_.data() : nullptr,
                                     y_at_forget_.data(), z_at_forget_.data(), state, b, e, dt, have_reference, pack);
    }, owners);
    moved = m2.first;
    spring_clock = m2.second;
#ifdef __AVX2__
    if (pack) rows_packed_ = true;
#endif
  }
  if (sc.ballistic) check_ballistic_joins();
  {
    // What the kick packed is for this step's force evaluation only, also
    // when the list build throws before it.
    struct ForgetPacked {
      DemSystem& s;
      ~ForgetPacked() { s.rows_packed_ = false; }
    } forget{*this};
    const bool moved_too_far = !(moved <= limit);  // NaN counts as moved
    const bool rebuild = need_rebuild_ || moved_too_far || !have_reference;
    if (sc.ballistic && !rebuild && !(spring_clock <= limit)) forget_separated_springs();
    if (rebuild) rebuild_neighbors();
    compute_forces(true);
  }
  if (!sc.sleeping && !sc.adaptive_timestep) {
    auto kick = [&](int b, int e) {
      kick_block(p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(),
                 p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(), p_.inv_mass.data(),
                 p_.inv_inertia.data(), b, e, half);
    };
    if (nt <= 1) {
      kick(0, n);
    } else {
      team_.run(nt, [&](int tid, int nw) {
        int b, e;
        owner_block(n, tid, nw, b, e);
        kick(b, e);
      });
    }
  } else {
    // Second half kick, the sleep test and the largest speed in one pass.
    const double g = norm(settings_.gravity);
    const double vs2 = sc.sleep_speed * sc.sleep_speed, as = sc.sleep_acceleration * g;
    const auto [v2max, quiet_max] = parallel_blocks_max2(team_, n, nt, [&](int b, int e) {
      return kick_sleep_test_block(p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(),
                                   p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(),
                                   p_.inv_mass.data(), p_.inv_inertia.data(), p_.mass.data(), p_.radius.data(),
                                   quiet_time_.data(), state, b, e, dt, sc.sleeping, vs2, as);
    }, owners);
    diag_.max_speed = std::sqrt(v2max);
    // Nothing to change when no wake was requested, no awake grain has been
    // quiet for the sleep time and no state changed since the last count (the
    // usual step while a pour goes on).
    const bool no_transition = sc.sleeping && asleep_count_epoch_ == sleep_epoch_ && quiet_max < sc.sleep_time &&
                               (n == 0 || std::memchr(wake_.data(), 1, static_cast<std::size_t>(n)) == nullptr);
    if (sc.sleeping && !no_transition) {
      std::size_t asleep = 0;
      for (int i = 0; i < n; ++i) {
        if (wake_[i]) {
          wake_[i] = 0;
          if (state[i] == kAsleep && p_.z[i] >= wake_floor_) {
            state[i] = kWoken; quiet_time_[i] = 0.0; ++diag_.wakes; ++sleep_epoch_;
          }
        } else if (state[i] == kAwake && quiet_time_[i] >= sc.sleep_time) {
          state[i] = kAsleep;
          p_.vx[i] = p_.vy[i] = p_.vz[i] = 0.0;
          p_.wx[i] = p_.wy[i] = p_.wz[i] = 0.0;
          ++diag_.sleeps; ++sleep_epoch_;
        }
        asleep += state[i] == kAsleep;
      }
      diag_.asleep = asleep;
      asleep_count_epoch_ = sleep_epoch_;
    }
  }
  diag_.ballistic = ballistic_.size();
  // A moving wall is a source: the work it does on the grains this step.
  if (energy_ref_valid_)
    for (const Wall& w : walls_)
      if (w.velocity.x != 0.0 || w.velocity.y != 0.0 || w.velocity.z != 0.0) energy_ref_ -= dot(w.tally.force, w.velocity) * dt;
  time_ += dt;
  ++steps_;
  // The first step sets the guard's reference (so even a short run is checked).
  if (settings_.energy_check_interval > 0 && (!energy_ref_valid_ || steps_ % settings_.energy_check_interval == 0)) check_energy();
}

}  // namespace sim
