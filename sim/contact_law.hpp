// Hertz normal contact with restitution-based viscous damping and a
// Cundall-Strack tangential spring with Coulomb limit and per-contact history:
// the LIGGGHTS 3.8 "model hertz tangential history" law, written once.
//
// The law is a template over the lane type: ScalarLanes runs one contact in
// doubles, and the Highway lanes of wide_law.cpp run four or eight at once
// (both outcomes of each branch computed and the right one selected per lane).
// The operations are the same, in the same order, for every lane type.
//
// The two variants are policy types, chosen at compile time so the hot loop
// has no branch on them:
//  - LiggghtsRules: the peer engine's rules (read from its source):
//    * shear history += v_t,rel dt, then projected onto the new tangent plane
//      without restoring its length;
//    * F_t = -k_t xi with k_t at the current overlap; if |F_t| > mu |F_n| it is
//      cut back to the cap, xi rescaled, and no tangential damping that step;
//      otherwise F_t -= gamma_t v_t;
//    * F_n = k_n delta - gamma_n v_n is never clipped (slightly attractive at the
//      end of a contact) and the cap uses |F_n| including damping.
//  - CorrectedRules: the normal force is clipped at zero and its damping
//    recalibrated (beta_clipped) so the restitution is still exactly e; the
//    spring is rotated into the tangent plane with its magnitude kept; the
//    Coulomb cap bounds the whole tangential force, damping included, so gross
//    sliding obeys the rigid-body impulse theory; a separated pair forgets its
//    spring at once (LIGGGHTS keeps it until the next neighbour rebuild).
#pragma once
#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/vec3.hpp"
#include "sim/material.hpp"

namespace sim {

using common::Vec3;

enum class ContactLaw { Liggghts, Corrected };

// The laws by the names files and the command line give them.
inline const std::vector<std::pair<std::string, ContactLaw>>& contact_law_names() {
  static const std::vector<std::pair<std::string, ContactLaw>> names{{"liggghts", ContactLaw::Liggghts},
                                                                     {"corrected", ContactLaw::Corrected}};
  return names;
}
inline const char* contact_law_name(ContactLaw law) {
  for (const auto& [name, l] : contact_law_names())
    if (l == law) return name.c_str();
  return "unknown";
}

// The Hertz constants. With s = sqrt(R* delta):
//   k_n = 4/3 E* s (F_n = k_n delta),  k_t = 8 G* s,
//   gamma = -2 sqrt(5/6) beta sqrt(S m*) with S_n = 2 E* s and S_t = 8 G* s,
//   elastic energy 8/15 E* s delta^2 (the integral of F_n) + k_t xi^2 / 2.
namespace hertz {
inline constexpr double kNormal = 4.0 / 3.0;
inline constexpr double kTangential = 8.0;
inline constexpr double kSqrtFiveSixths = 0.91287092917527685576;
inline constexpr double kDamping = -2.0 * kSqrtFiveSixths;
inline constexpr double kNormalEnergy = 8.0 / 15.0;
// A sphere's tangential stiffness acts on translation and rotation together:
// 1/m + R^2/I = 3.5/m for a solid sphere.
inline constexpr double kRotationalFactor = 3.5;
}  // namespace hertz

// What both variants share: the elastic energy and force of a contact, and
// the stiffness that bounds the time step.
struct HertzHistory {
  // F_n without damping.
  static double elastic_normal_force(const PairCoefficients& pc, double r_eff, double delta) {
    return hertz::kNormal * pc.effective_youngs * std::sqrt(r_eff * delta) * delta;
  }
  // Normal and tangential springs' energy, xi2 = |xi|^2.
  static double elastic_energy(const PairCoefficients& pc, double r_eff, double delta, double xi2) {
    const double sq = std::sqrt(r_eff * delta);
    return hertz::kNormalEnergy * pc.effective_youngs * sq * delta * delta +
           0.5 * hertz::kTangential * pc.effective_shear * sq * xi2;
  }
  // Normal plus rotation-scaled tangential stiffness per sqrt(R* delta): the
  // adaptive step's bound omega^2 = this sqrt(R* delta) / m*.
  static double step_stiffness(double effective_youngs, double effective_shear) {
    return hertz::kNormal * effective_youngs + hertz::kRotationalFactor * hertz::kTangential * effective_shear;
  }
};

struct LiggghtsRules : HertzHistory {
  static constexpr ContactLaw kLaw = ContactLaw::Liggghts;
  static constexpr bool kClipsNormal = false;
  static constexpr bool kCapsWholeTangential = false;
  static double beta(const PairCoefficients& pc) { return pc.beta; }
};

struct CorrectedRules : HertzHistory {
  static constexpr ContactLaw kLaw = ContactLaw::Corrected;
  static constexpr bool kClipsNormal = true;
  static constexpr bool kCapsWholeTangential = true;
  static double beta(const PairCoefficients& pc) { return pc.beta_clipped; }
};

template <ContactLaw Law>
using LawRules = std::conditional_t<Law == ContactLaw::Liggghts, LiggghtsRules, CorrectedRules>;

// One contact per lane, in doubles.
struct ScalarLanes {
  using V = double;
  using M = bool;
  static V set(double a) { return a; }
  static V sqrt(V a) { return std::sqrt(a); }
  static V abs(V a) { return std::fabs(a); }
  static V neg(V a) { return -a; }
  static V min(V a, V b) { return std::min(a, b); }
  static V select(M m, V a, V b) { return m ? a : b; }
  static M less(V a, V b) { return a < b; }
  static M greater(V a, V b) { return a > b; }
  static M and_not(M a, M b) { return !a && b; }
  static bool any(M m) { return m; }
};

// A lane's pair coefficients.
template <class L>
struct LawCoefficients {
  typename L::V youngs, shear_mod, friction, beta, s2e, s8g;
};

// Geometry and kinematics of a lane's contact.
template <class L>
struct LawInput {
  using V = typename L::V;
  V nx, ny, nz;     // unit normal from j (or the wall) towards i
  V overlap;        // delta > 0
  V vrx, vry, vrz;  // v_i - v_j (translational)
  V lx, ly, lz;     // c_i w_i + c_j w_j, c = R - delta/2 (lever arms)
  V r_eff, m_eff;   // R*, m*
};

template <class L>
struct LawOutput {
  using V = typename L::V;
  V fx, fy, fz;     // total force on i (on j: minus this)
  V tx, ty, tz;     // its tangential part F_t: torques T = -c n x F_t
  V sqrt_rd;        // sqrt(R* delta)
};

// Two grains' rows in lanes: position, radius, velocity, mass, spin, 1/m.
template <class L>
struct GrainLanes {
  typename L::V x, y, z, r, vx, vy, vz, m, wx, wy, wz, inv_m;
};

// A touching grain pair's geometry and kinematics, its lever arms, and its
// overlap relative to the smaller radius.
template <class L>
struct PairGeometry {
  LawInput<L> in;
  typename L::V li, lj, ratio;
};

// The functions over lanes, for one contact at a time.
#include "sim/contact_law_body.hpp"

// One contact through the law, in Vec3 terms (tests, the wall's one-contact
// loop, the rows near sleeping grains).
struct ContactState {
  Vec3 normal;   // unit vector from j (or the wall) towards i
  double overlap;
  Vec3 v_rel;    // v_i - v_j
  Vec3 w_lever;  // c_i w_i + c_j w_j
  double r_eff;
  double m_eff;
};

struct ContactForce {
  Vec3 force;       // total force on i (on j: minus this)
  Vec3 tangential;  // tangential part, for torques: T_i = -c_i n x F_t, T_j = -c_j n x F_t
};

template <ContactLaw Law>
inline ContactForce hertz_history(const PairCoefficients& pc, const ContactState& s, double dt, Vec3& shear,
                                  bool update_history) {
  const LawInput<ScalarLanes> in{s.normal.x, s.normal.y, s.normal.z, s.overlap, s.v_rel.x, s.v_rel.y, s.v_rel.z,
                                 s.w_lever.x, s.w_lever.y, s.w_lever.z, s.r_eff, s.m_eff};
  const LawOutput<ScalarLanes> o =
      hertz_law<Law, ScalarLanes>(law_coefficients<Law, ScalarLanes>(pc), in, dt, shear.x, shear.y, shear.z, update_history);
  return {Vec3{o.fx, o.fy, o.fz}, Vec3{o.tx, o.ty, o.tz}};
}

}  // namespace sim
