// Time-step bounds in the spirit of LIGGGHTS' check/timestep/gran: the Rayleigh
// wave time of the smallest, softest grain and the Hertz collision time of the
// stiffest pair at the largest expected impact speed.
#pragma once
#include <string>
#include <vector>

#include "sim/material.hpp"

namespace sim {

// pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)).
double rayleigh_time(const Material& m, double radius);
// Hertz contact duration 2.87 (m*^2 / (R* E*^2 v))^(1/5) (elastic, head-on).
double hertz_contact_time(double effective_youngs, double r_eff, double m_eff, double speed);
// Analytic elastic Hertz impact: maximum overlap and maximum force.
double hertz_max_overlap(double effective_youngs, double r_eff, double m_eff, double speed);
double hertz_max_force(double effective_youngs, double r_eff, double m_eff, double speed);

struct GrainKind { int material; double radius; };

struct TimestepBound {
  double rayleigh = 0.0;     // smallest Rayleigh time, s
  double hertz = 0.0;        // smallest Hertz collision time at max_speed, s
  double stable = 0.0;       // largest accepted dt, s
  double recommended = 0.0;  // default dt, s
  std::string limiting;      // which pair/grain sets the bound
};

// Fractions: dt <= 0.2 t_Rayleigh and dt <= 0.1 t_Hertz are accepted (the
// fractions LIGGGHTS warns at); the default takes half of that.
inline constexpr double kRayleighFraction = 0.2;
inline constexpr double kHertzFraction = 0.1;
inline constexpr double kRecommendedShare = 0.5;

TimestepBound timestep_bound(const MaterialTable& materials, const std::vector<GrainKind>& grains,
                             const std::vector<int>& wall_materials, double max_speed);

}  // namespace sim
