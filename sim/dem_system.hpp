// The DEM core: spheres, walls, contact law, neighbour list and the
// velocity-Verlet integrator (as LIGGGHTS' nve/sphere: half kick, drift, forces
// from x(n+1) and v(n+1/2), half kick).
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/contact_law.hpp"
#include "sim/material.hpp"
#include "sim/neighbor_list.hpp"
#include "sim/particles.hpp"
#include "sim/walls.hpp"

namespace sim {

struct SimulationSettings {
  double timestep = 0.0;          // s
  Vec3 gravity{0.0, 0.0, -9.81};  // m/s^2
  ContactLaw law = ContactLaw::Liggghts;
  double skin = 0.0;              // m; 0 = 10% of the smallest diameter
  int threads = 1;
  // Stop with an error when an overlap exceeds this fraction of the smaller radius.
  double max_overlap_ratio = 0.1;
};

// Raised when the state becomes unphysical (NaN, blow-up, excessive overlap).
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct StepDiagnostics {
  double max_overlap_ratio = 0.0;  // largest delta / min(R_i, R_j) of the last force evaluation
  std::int64_t neighbor_rebuilds = 0;
  std::size_t neighbor_pairs = 0;
};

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
  std::int64_t step_count() const { return steps_; }
  const SimulationSettings& settings() const { return settings_; }
  const MaterialTable& materials() const { return materials_; }
  const ParticleArrays& particles() const { return p_; }
  // Changing positions or velocities only; add grains with add_particle().
  ParticleArrays& particles_mutable() { invalidate_neighbors(); return p_; }
  const std::vector<Wall>& walls() const { return walls_; }
  Wall& wall(std::size_t k) { invalidate_neighbors(); return walls_[k]; }
  const StepDiagnostics& diagnostics() const { return diag_; }

  double kinetic_energy() const;   // translational + rotational, J
  double potential_energy() const; // gravitational, relative to the origin, J
  // Checks that every particle is finite; throws SimulationError otherwise.
  void check_finite() const;
  void invalidate_neighbors() { forces_valid_ = false; need_rebuild_ = true; }

 private:
  template <ContactLaw Law> void compute_forces(bool update_history);
  void compute_forces(bool update_history);
  void rebuild_neighbors();

  MaterialTable materials_;
  SimulationSettings settings_;
  ParticleArrays p_;
  std::vector<Wall> walls_;
  NeighborList list_;
  // Per wall: particles within the skin at the last rebuild, and per-particle history.
  std::vector<std::vector<int>> wall_candidates_;
  std::vector<std::vector<Vec3>> wall_shear_;
  // Per wall and candidate, written by the contact loop and read by the tally,
  // so the tally does not recompute the geometry.
  struct WallHit {
    Vec3 force;   // exerted on the wall
    Vec3 point;   // contact point
    Vec3 normal;  // from the wall into the grain
    bool touching = false;
  };
  std::vector<std::vector<WallHit>> wall_hits_;
  std::vector<double> x_at_build_, y_at_build_, z_at_build_;
  std::vector<std::vector<double>> thread_buffers_;  // per-thread f and torque, 6N
  std::vector<double> thread_max_overlap_;
  StepDiagnostics diag_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  bool need_rebuild_ = true;
  bool forces_valid_ = false;
};

}  // namespace sim
