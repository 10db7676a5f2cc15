// Materials and per-pair interaction coefficients, mixed as in LIGGGHTS 3.8
// (Hertz with history): effective Young's and shear moduli from each side.
#pragma once
#include <string>
#include <vector>

namespace sim {

struct Material {
  std::string name;
  double youngs_modulus = 0.0;  // Pa
  double poisson_ratio = 0.0;   // -
  double density = 0.0;         // kg/m^3
};

// What the user states for a pair of materials.
struct PairInteraction {
  double friction = 0.0;     // Coulomb coefficient, sliding
  double restitution = 1.0;  // normal coefficient of restitution, (0, 1]
  // Room for rolling resistance (not used by the current laws).
  double rolling_friction = 0.0;
};

// Derived, ready for the contact kernel.
struct PairCoefficients {
  double effective_youngs = 0.0;  // E*: 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2
  double effective_shear = 0.0;   // G*: 1/G* = 2(2-nu1)(1+nu1)/E1 + 2(2-nu2)(1+nu2)/E2
  double friction = 0.0;
  double restitution = 1.0;
  double beta = 0.0;              // ln e / sqrt(ln^2 e + pi^2), LIGGGHTS' damping factor
  double beta_clipped = 0.0;      // damping factor giving exact e when Fn is clipped at 0
  double sqrt_two_youngs = 0.0;   // sqrt(2 E*), sqrt(8 G*): the damping's constant factors
  double sqrt_eight_shear = 0.0;
  // HertzHistory::step_stiffness: normal plus (rotational-inertia-scaled) tangential
  // stiffness per sqrt(R* delta), the adaptive step's bound; rounded once here
  // so every contact loop computes the same bound.
  double step_stiffness = 0.0;
  double rolling_friction = 0.0;
  bool defined = false;
};

class MaterialTable {
 public:
  // Returns the index of the new material; names must be unique.
  int add_material(const Material& m);
  void set_interaction(int a, int b, const PairInteraction& p);

  int size() const { return static_cast<int>(materials_.size()); }
  int find(const std::string& name) const;  // -1 if absent
  const Material& material(int i) const { return materials_[i]; }
  const PairCoefficients& pair(int a, int b) const { return pairs_[a * stride_ + b]; }
  bool has_pair(int a, int b) const { return pair(a, b).defined; }
  // The table itself, for kernels that index it as pair_data()[a * pair_stride() + b].
  const PairCoefficients* pair_data() const { return pairs_.data(); }
  int pair_stride() const { return stride_; }

 private:
  void grow();
  std::vector<Material> materials_;
  std::vector<PairCoefficients> pairs_;
  int stride_ = 0;
};

// LIGGGHTS' beta from restitution. With the unclipped Hertz-damped law the
// rebound velocity ratio equals e exactly (verified numerically in tests).
double damping_beta(double restitution);
// The beta that yields restitution e when the normal force is clipped at zero
// (the `corrected` law). Found by bisection on the dimensionless impact, which is
// speed independent for Hertz stiffness with delta^(1/4) damping.
double damping_beta_clipped(double restitution);
// Restitution of the dimensionless Hertz-damped impact for a given beta.
double hertz_restitution(double beta, bool clip_attractive);

}  // namespace sim
