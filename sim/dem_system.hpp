// The DEM core: spheres, walls, contact law, neighbour list and the
// velocity-Verlet integrator (as LIGGGHTS' nve/sphere: half kick, drift, forces
// from x(n+1) and v(n+1/2), half kick).
#pragma once
#include <optional>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/units.hpp"
#include "sim/contact_law.hpp"
#include "sim/dem_parts.hpp"
#include "sim/material.hpp"
#include "sim/neighbor_list.hpp"
#include "sim/packed_rows.hpp"
#include "sim/particles.hpp"
#include "sim/thread_team.hpp"
#include "sim/walls.hpp"
#include "sim/wide_law.hpp"
#include "sim/worker_choice.hpp"

namespace sim {

// Shortcuts that skip work a scene does not need; each has its own switch and
// all are off by default (the brute-force run). Thresholds are physical.
struct Shortcuts {
  // Sleeping grains: a grain whose speed (and spin times radius) stays below
  // sleep_speed and whose net force stays below sleep_acceleration * m g for
  // sleep_time is no longer integrated; its contacts keep their forces and
  // history and still load the walls. It wakes when a new contact forms on it
  // or a contact's normal force changes by more than wake_force * its weight.
  bool sleeping = false;
  double sleep_speed = 1e-3;        // m/s
  double sleep_acceleration = 0.01; // multiple of |g|; a frozen grain's residual force unbalances the bed by at most this
  double sleep_time = 0.02;         // s
  double wake_force = 0.05;         // of the grain's weight
  // Ballistic free flight: a grain added far from everything moves on its exact
  // parabola outside the neighbour list until it comes within one skin of a
  // grain or a wall (velocity Verlet is exact for a constant force, so the
  // trajectory is the one the DEM would integrate).
  bool ballistic = false;
  // Adaptive time step: dt = min(max_timestep, oscillation_fraction / omega_max,
  // hertz_fraction * t_Hertz(2 v_max)) from the stiffest current contact and
  // the fastest grain, never above max_timestep (the hard bound).
  bool adaptive_timestep = false;
  std::optional<double> max_timestep;  // s; unset: the nominal time step (no gain)
  double oscillation_fraction = 0.2;
  double hertz_fraction = 0.1;
};

struct SimulationSettings {
  double timestep = 0.0;          // s
  Vec3 gravity{0.0, 0.0, -common::kGravity};  // m/s^2
  ContactLaw law = ContactLaw::Liggghts;
  std::optional<double> skin;     // m; unset: automatic_skin() of the largest grain, fixed at the first list build
  // The team: the force evaluation is cut into this many blocks, and the
  // results are deterministic for it (bit for bit, whichever threads run it).
  int threads = 1;
  // Choose by measurement, every few seconds, whether one thread or the whole
  // team runs the blocks (WorkerChoice); off: the whole team runs them.
  bool choose_workers = false;
  // Use the whole team only with at least this many grains per thread (the
  // seam between the blocks costs more than it saves on a small bed: see
  // docs/threads.md). Unset: always the whole team. Deterministic: it depends only on N.
  std::optional<int> min_grains_per_thread;
  // Stop with an error when an overlap exceeds this fraction of the smaller radius.
  double max_overlap_ratio = 0.1;
  // Energy guard: every this many steps (unset: never) the mechanical energy
  // (kinetic + gravitational + elastic in the contacts) is compared with the
  // last check plus what added grains brought; without a source it can only
  // fall (damping, friction), so a rise beyond energy_tolerance times the
  // kinetic + elastic energy stops the run (a blow-up, or a step too large).
  std::optional<int> energy_check_interval = 1000;
  double energy_tolerance = 0.05;
  // Every this many neighbour-list builds (unset: never), the grains are renumbered
  // in cell order (z, then y, then x) before the build, so that neighbours are
  // close in memory. Changes only the order of force sums; deterministic.
  std::optional<int> sort_every;
  // The contact law on many contacts at once, as wide as the CPU allows
  // (wide_law.hpp: AVX-512 eight, AVX2 four; chosen at run time), with the
  // touching pairs found four at a time in AVX2 builds. Rows near a sleeping
  // grain take the one-pair loop with its wake tests. The same law, equal to
  // rounding; false runs the one-contact-at-a-time loops, which the tests
  // compare it with.
  bool four_wide_contacts = true;
  Shortcuts shortcuts;
};

// What a grain is doing (sleeping and ballistic only with those shortcuts on).
enum class GrainState : char { Asleep = 0, Awake = 1, Woken = 2, Ballistic = 3 };

// Raised when the state becomes unphysical (NaN, blow-up, excessive overlap).
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct StepDiagnostics {
  double max_overlap_ratio = 0.0;  // largest delta / min(R_i, R_j) of the last force evaluation
  std::int64_t neighbor_rebuilds = 0;
  std::int64_t spring_forgets = 0;  // separated springs forgotten between builds (ballistic flight)
  std::size_t neighbor_pairs = 0;
  std::size_t asleep = 0, ballistic = 0;  // grains in those states after the last step
  std::int64_t wakes = 0, sleeps = 0;      // transitions so far
  double max_speed = 0.0;                  // largest grain speed after the last step, m/s
};


template <ContactLaw Law, bool Shortcut>
class ForcePass;  // one force evaluation, in stages (sim/contact_forces.cpp)

class DemSystem {
 public:
  DemSystem(MaterialTable materials, SimulationSettings settings);

  std::size_t add_particle(const Vec3& pos, const Vec3& vel, const Vec3& omega, double radius,
                           int material);
  std::size_t add_wall(const Wall& wall);

  // Advance one time step.
  void step();
  void run(std::int64_t steps) { for (std::int64_t s = 0; s < steps; ++s) step(); }

  double time() const { return time_; }
  // Length of the last step (the nominal step unless the adaptive step is on).
  double last_timestep() const { return last_dt_; }
  // Advances the clock without integrating: the bed is taken as frozen (used
  // by the quiet-window fast-forward once the bed is at rest).
  void skip_time(double duration) { time_ += duration; }
  GrainState state(std::size_t i) const { return static_cast<GrainState>(state_[i]); }
  // Wakes every grain (e.g. before the bed is disturbed from outside).
  void wake_all();
  // Sleeping grains whose centre lies below z ignore wake requests (the
  // deep-bed rest while a step pours); -infinity (the default) lifts it.
  void set_wake_floor(double z) { sleep_.wake_floor = z; }
  double wake_floor() const { return sleep_.wake_floor; }
  std::int64_t step_count() const { return steps_; }
  const SimulationSettings& settings() const { return settings_; }
  const MaterialTable& materials() const { return materials_; }
  const ParticleArrays& particles() const { return p_; }
  // Changing positions or velocities only; add grains with add_particle().
  ParticleArrays& particles_mutable() { invalidate_neighbors(); energy_.valid = false; return p_; }
  const std::vector<Wall>& walls() const { return walls_; }
  Wall& wall(std::size_t k) { invalidate_neighbors(); energy_.valid = false; return walls_[k]; }
  // Moves wall k rigidly to `point` at `velocity`, by far less than the
  // neighbour skin (a tube on its mount moves micrometres): the contact lists
  // stay valid, and the energy guard counts the wall's work.
  void move_wall(std::size_t k, const Vec3& point, const Vec3& velocity) {
    walls_[k].point = point;
    walls_[k].velocity = velocity;
  }
  const StepDiagnostics& diagnostics() const { return diag_; }

  // Threads running the team's blocks (1 to team_threads()): the run time
  // depends on it, the results do not.
  int workers() const { return std::max(1, std::min(threads_.workers, team_threads())); }
  // Fixes the workers (until the next choice, when choose_workers is on).
  void set_workers(int w) { threads_.workers = std::max(1, w); }
  const WorkerChoice& worker_choice() const { return threads_.choice; }
  // The team for the current grain count.
  int team_threads() const {
    const int nt = settings_.threads;
    if (!settings_.min_grains_per_thread || nt <= 1) return nt;
    return static_cast<int>(p_.size()) >= nt * *settings_.min_grains_per_thread ? nt : 1;
  }
  double kinetic_energy() const;   // translational + rotational, J
  double potential_energy() const; // gravitational, relative to the origin, J
  // Checks that every particle is finite and inside the domain (when one is
  // set); throws SimulationError naming the grain otherwise.
  void check_finite() const;
  // Elastic energy stored in the touching contacts (normal Hertz and
  // tangential springs), J.
  double elastic_energy() const;
  // The load each grain carries (N): the sum of its contacts' elastic normal
  // forces, 4/3 E* sqrt(R* delta) delta, with grains and walls. A grain at
  // rest under n layers carries a few times n of its weights; one in flight 0.
  std::vector<double> contact_load() const;
  // The energy guard (see SimulationSettings::energy_check_interval); step()
  // calls it at that interval, callers may call it at any time.
  void check_energy();
  // A box no grain may leave (e.g. the tube with a margin): leaving it means
  // the grain passed through a wall.
  void set_domain(const Vec3& lo, const Vec3& hi) { domain_lo_ = lo; domain_hi_ = hi; has_domain_ = true; }
  void invalidate_neighbors() { forces_valid_ = false; need_rebuild_ = true; }

  // The complete dynamic state (grains, contact history, neighbour list, grain
  // states, clock), so that a system built with the same materials, settings
  // and walls continues bit for bit after load_state().
  void save_state(StateArchive& a, const std::string& prefix) const;
  void load_state(const StateArchive& a, const std::string& prefix);

 private:
  template <ContactLaw Law, bool Shortcut>
  friend class ForcePass;
  void compute_forces(bool update_history);
  void rebuild_neighbors();
  void note_one_material();
  void size_packed_rows();  // packed_rows_ and packed_sums_ for every grain
  void sort_grains_by_cell();
  double choose_timestep();
  std::string describe_overlap(double worst_ratio) const;
  template <class Self, class F> static void visit_state_arrays(Self& self, F&& f);
  // The passes of step() (sim/step_passes.cpp).
  struct Drift {
    double moved = 0.0;           // largest squared displacement of an awake grain since the list build
    double spring_clock = 1e300;  // ... of a grain not asleep since the last spring forget
    bool have_reference = false;  // the list's reference positions are those of these grains
  };
  Drift first_half_kick_and_drift(double dt);
  void forces_after_drift(const Drift& d);
  double second_half_kick(double dt);
  void sleep_transitions(double quiet_max);
  void check_ballistic_joins();
  void return_isolated_to_flight();
  void forget_separated_springs();

  MaterialTable materials_;
  SimulationSettings settings_;
  ParticleArrays p_;
  std::vector<Wall> walls_;
  std::vector<WallGrains> wall_grains_;  // per wall
  NeighborList list_;
  std::vector<double> x_at_build_, y_at_build_, z_at_build_;
  double top_at_build_ = -1e300;   // highest grain top (z + r) in the list at the last rebuild
  static void clear_tally(WallTally& tally);
  // Wall w's contacts with its candidates [cb, ce) (sim/wall_contacts.cpp),
  // added to their grains, and their share of the wall's tally (cleared
  // first); returns the largest overlap ratio.
  template <ContactLaw Law, bool Shortcut>
  double wall_contacts(std::size_t w, int cb, int ce, int tid, bool update_history, double& omega2, WallTally& tally);
  template <ContactLaw Law, bool Shortcut>
  double wall_contact_one(std::size_t w, int c, bool update_history, double& omega2, detail::TallySums& sums,
                          WallTally& tally);
  ThreadSchedule threads_;
  void split_team(int team);
  // Thread tid's grains in the per-grain passes (kick, drift, packing): its
  // block of the force split when one is made for this team, so that a core
  // finds its grains' data in its own cache from pass to pass (with equal
  // shares, 150 of the 2026 grains of a filling step changed cores twice per
  // step); else equal shares. The passes work grain by grain and take maxima, so any split
  // gives the same results.
  void owner_block(int n, int tid, int team, int& b, int& e) const;
  // x, y, z, r | vx, vy, vz, m | wx, wy, wz, 1/m per grain, one record each
  // (packed_rows.hpp), for the wide kernels.
  detail::LineBuffer packed_rows_;
  // The wide pair kernel's sums, a grain's fx, fy, fz, 0 | tx, ty, tz, 0
  // in one line: one 32-byte add per grain and contact instead of six
  // scattered ones. They start at the weight and go to f after the pairs.
  detail::LineBuffer packed_sums_;
  // Set by the fused half kick and drift for the next force evaluation: the
  // rows above are packed, and the packed sums start at the weight.
  bool rows_packed_ = false;
  int one_material_ = -1;  // every grain's material at the last list build or load, -1 if mixed
  std::vector<char> state_;  // GrainState per grain
  SleepSets sleep_;
  BallisticFlight flight_;
  EnergyGuard energy_;
  double hertz_coefficient_ = 0.0; // t_Hertz(v) = coefficient * v^-1/5 for the stiffest pair
  double omega2_max_ = 0.0;
  double last_dt_ = 0.0;
  Vec3 domain_lo_, domain_hi_;
  bool has_domain_ = false;
  StepDiagnostics diag_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  bool need_rebuild_ = true;
  bool forces_valid_ = false;
};

}  // namespace sim
