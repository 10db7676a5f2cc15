// A load path's mount as a linear structure with one mode: the gauge reads
// the mount's deflection times its stiffness, x, driven by the DEM force F:
//   x'' + 2 zeta w x' + w^2 x = w^2 F,   w = 2 pi f_n.
// Integrated exactly for a force held constant over each interval (zero-order
// hold), by the matrix exponential of the augmented system, so an impulse rings
// at f_n and decays with zeta whatever the DEM step.
#pragma once
#include <array>
#include <vector>

namespace rig {

struct MountSpec {
  double natural_frequency = 40.0;  // Hz
  double damping_ratio = 0.05;      // -
  double effective_mass = 0.4;      // kg moving with the load path; k = m (2 pi f_n)^2
  double stiffness() const;         // N/m
};

class MountModel {
 public:
  explicit MountModel(const MountSpec& spec);
  // Advance by `dt` with the force held at `force` (N); returns the new reading.
  double advance(double force, double dt);
  double reading() const { return x_; }   // N (deflection times stiffness)
  double rate() const { return v_; }      // N/s
  void reset(double reading) { x_ = reading; v_ = 0.0; }
  const MountSpec& spec() const { return spec_; }
  // Dynamic state (reading, rate and the cached discretisation) for a restart.
  std::vector<double> state() const;
  void set_state(const std::vector<double>& s);

 private:
  void discretise(double dt);
  MountSpec spec_;
  double x_ = 0.0, v_ = 0.0;
  double cached_dt_ = -1.0;
  std::array<double, 4> phi_{};   // state transition, row-major 2x2
  std::array<double, 2> gamma_{}; // input response
};

}  // namespace rig
