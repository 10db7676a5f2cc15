// One DEM step as a sequence of named passes (velocity Verlet, as LIGGGHTS'
// nve/sphere): the first half kick and drift, the ballistic grains' joins,
// the list rebuild decision and the forces, the second half kick with the
// sleep test, the sleep transitions, and the clock with the energy guard.
#include <chrono>
#include <cmath>
#include <cstring>

#include "sim/dem_system.hpp"
#include "sim/grain_passes.hpp"
#include "sim/parallel.hpp"

namespace sim {

using namespace detail;

void DemSystem::step() {
  if (settings_.choose_workers) {
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    threads_.workers = threads_.choice.at_step(now, team_threads());
  }
  if (!forces_valid_) {
    // First evaluation (as LIGGGHTS' setup): forces without advancing history.
    if (need_rebuild_) rebuild_neighbors();
    compute_forces(false);
  }
  const double dt = choose_timestep();
  last_dt_ = dt;
  const Drift drift = first_half_kick_and_drift(dt);
  if (settings_.shortcuts.ballistic) check_ballistic_joins();
  forces_after_drift(drift);
  const double quiet_max = second_half_kick(dt);
  if (settings_.shortcuts.sleeping) sleep_transitions(quiet_max);
  diag_.ballistic = flight_.grains.size();
  // A moving wall is a source: the work it does on the grains this step.
  for (const Wall& w : walls_)
    if (w.velocity.x != 0.0 || w.velocity.y != 0.0 || w.velocity.z != 0.0) energy_.add(-dot(w.tally.force, w.velocity) * dt);
  time_ += dt;
  ++steps_;
  // The first step sets the guard's reference (so even a short run is checked).
  if (settings_.energy_check_interval && (!energy_.valid || steps_ % *settings_.energy_check_interval == 0)) check_energy();
}

// Half kick and drift; the largest displacement since the last list build
// is found in the same pass (it decides the rebuild), and with ballistic
// flight the largest since the last spring forget.
DemSystem::Drift DemSystem::first_half_kick_and_drift(double dt) {
  const Shortcuts& sc = settings_.shortcuts;
  const int n = static_cast<int>(p_.size());
  const int nt = workers();  // the per-grain passes give the same results for any split
  Drift d;
  d.have_reference = !need_rebuild_ && x_at_build_.size() == p_.size();
  const bool have_reference = d.have_reference;
  const auto owners = [&](int tid, int team, int& b, int& e) { owner_block(n, tid, team, b, e); };
#ifdef __AVX2__
  // With the wide contacts the pass also packs the rows and starts the
  // packed sums at the weight, each grain by the thread that owns it in the
  // force split (see compute_forces).
  auto packing = [&] {
    size_packed_rows();
    return DriftOutputs{p_.radius.data(), p_.mass.data(), packed_rows_.data(), packed_rows_.data() + kVelocityRow,
                        packed_rows_.data() + kSpinRow, packed_sums_.data(), packed_sums_.data() + kTorqueRow,
                        settings_.gravity};
  };
#endif
  if (!sc.sleeping && !sc.ballistic) {
    // Brute force: every grain awake; contiguous SIMD loops per thread block
    // (a free function with restrict parameters: a lambda's captured pointers
    // are reloaded after every store and the loop stays scalar).
    KickDriftArrays a{p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                      p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(), p_.fy.data(), p_.fz.data(),
                      p_.tx.data(), p_.ty.data(), p_.tz.data(), p_.inv_mass.data(), p_.inv_inertia.data(),
                      x_at_build_.data(), y_at_build_.data(), z_at_build_.data()};
#ifdef __AVX2__
    if (settings_.four_wide_contacts) {
      const DriftOutputs o = packing();
      d.moved = parallel_blocks_max(threads_.team, n, nt, [&](int b, int e) { return kick_drift_pack(a, o, b, e, dt, have_reference); }, owners);
      rows_packed_ = true;
      return d;
    }
#endif
    d.moved = parallel_blocks_max(threads_.team, n, nt, [&](int b, int e) { return kick_drift(a, b, e, dt, have_reference); }, owners);
    return d;
  }
  const bool clock = sc.ballistic && flight_.x_at_forget.size() == p_.size();
  const DriftOutputs* pack = nullptr;
#ifdef __AVX2__
  DriftOutputs o{};
  if (settings_.four_wide_contacts) {
    o = packing();
    pack = &o;
  }
#endif
  char* state = state_.data();
  const auto m2 = parallel_blocks_max2(threads_.team, n, nt, [&](int b, int e) {
    return kick_drift_states_block(p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                                   p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(), p_.fy.data(),
                                   p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(), p_.inv_mass.data(),
                                   p_.inv_inertia.data(), x_at_build_.data(), y_at_build_.data(),
                                   z_at_build_.data(), clock ? flight_.x_at_forget.data() : nullptr,
                                   flight_.y_at_forget.data(), flight_.z_at_forget.data(), state, b, e, dt, have_reference, pack);
  }, owners);
  d.moved = m2.first;
  d.spring_clock = m2.second;
  if (pack) rows_packed_ = true;
  return d;
}

// The list is rebuilt when a grain has moved half a skin (or the list is
// stale); with ballistic flight the springs of separated pairs are forgotten
// when a grain has moved half a skin since the last forget. Then the forces.
void DemSystem::forces_after_drift(const Drift& d) {
  // What the kick packed is for this step's force evaluation only, also
  // when the list build throws before it.
  struct ForgetPacked {
    DemSystem& s;
    ~ForgetPacked() { s.rows_packed_ = false; }
  } forget{*this};
  // Without a skin yet (no grains listed so far) every step rebuilds.
  const double skin = settings_.skin.value_or(0.0), limit = 0.25 * skin * skin;
  const bool moved_too_far = !(d.moved <= limit);  // NaN counts as moved
  const bool rebuild = need_rebuild_ || moved_too_far || !d.have_reference;
  if (settings_.shortcuts.ballistic && !rebuild && !(d.spring_clock <= limit)) forget_separated_springs();
  if (rebuild) rebuild_neighbors();
  compute_forces(true);
}

// The second half kick; with sleeping or the adaptive step, in the same pass
// the sleep test and the largest speed. Returns the longest quiet time of an
// awake grain (0 without sleeping).
double DemSystem::second_half_kick(double dt) {
  const Shortcuts& sc = settings_.shortcuts;
  const int n = static_cast<int>(p_.size());
  const int nt = workers();
  if (!sc.sleeping && !sc.adaptive_timestep) {
    const double half = 0.5 * dt;
    auto kick = [&](int b, int e) {
      kick_block(p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(),
                 p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(), p_.inv_mass.data(),
                 p_.inv_inertia.data(), b, e, half);
    };
    if (nt <= 1) {
      kick(0, n);
    } else {
      threads_.team.run(nt, [&](int tid, int nw) {
        int b, e;
        owner_block(n, tid, nw, b, e);
        kick(b, e);
      });
    }
    return 0.0;
  }
  const double g = norm(settings_.gravity);
  const double vs2 = sc.sleep_speed * sc.sleep_speed, as = sc.sleep_acceleration * g;
  const char* state = state_.data();
  const auto owners = [&](int tid, int team, int& b, int& e) { owner_block(n, tid, team, b, e); };
  const auto [v2max, quiet_max] = parallel_blocks_max2(threads_.team, n, nt, [&](int b, int e) {
    return kick_sleep_test_block(p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(),
                                 p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(),
                                 p_.inv_mass.data(), p_.inv_inertia.data(), p_.mass.data(), p_.radius.data(),
                                 sleep_.quiet_time.data(), state, b, e, dt, sc.sleeping, vs2, as);
  }, owners);
  diag_.max_speed = std::sqrt(v2max);
  return quiet_max;
}

// Wake requests raised by the contact pass are granted, and grains quiet for
// the sleep time fall asleep (at rest). Nothing to do when no wake was
// requested, no awake grain has been quiet that long and no state changed
// since the last count (the usual step while a pour goes on).
void DemSystem::sleep_transitions(double quiet_max) {
  const Shortcuts& sc = settings_.shortcuts;
  const int n = static_cast<int>(p_.size());
  const bool no_transition = sleep_.count_epoch == sleep_.epoch && quiet_max < sc.sleep_time &&
                             (n == 0 || std::memchr(sleep_.wake.data(), 1, static_cast<std::size_t>(n)) == nullptr);
  if (no_transition) return;
  char* state = state_.data();
  std::size_t asleep = 0;
  for (int i = 0; i < n; ++i) {
    if (sleep_.wake[i]) {
      sleep_.wake[i] = 0;
      if (state[i] == kAsleepState && p_.z[i] >= sleep_.wake_floor) {
        state[i] = kWokenState; sleep_.quiet_time[i] = 0.0; ++diag_.wakes; ++sleep_.epoch;
      }
    } else if (state[i] == kAwakeState && sleep_.quiet_time[i] >= sc.sleep_time) {
      state[i] = kAsleepState;
      p_.vx[i] = p_.vy[i] = p_.vz[i] = 0.0;
      p_.wx[i] = p_.wy[i] = p_.wz[i] = 0.0;
      ++diag_.sleeps; ++sleep_.epoch;
    }
    asleep += state[i] == kAsleepState;
  }
  diag_.asleep = asleep;
  sleep_.count_epoch = sleep_.epoch;
}

}  // namespace sim
