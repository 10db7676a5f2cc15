// Hertz normal contact with restitution-based viscous damping and a
// Cundall-Strack tangential spring with Coulomb limit and per-contact history:
// the LIGGGHTS 3.8 "model hertz tangential history" law, as a stateless kernel.
//
// Two variants, chosen at compile time so the hot loop has no branch on them:
//  - Liggghts: reproduces the peer engine's rules (read from its source):
//    * shear history += v_t,rel dt, then projected onto the new tangent plane
//      without restoring its length;
//    * F_t = -k_t xi with k_t at the current overlap; if |F_t| > mu |F_n| it is
//      cut back to the cap, xi rescaled, and no tangential damping that step;
//      otherwise F_t -= gamma_t v_t;
//    * F_n = k_n delta - gamma_n v_n is never clipped (slightly attractive at the
//      end of a contact) and the cap uses |F_n| including damping.
//  - Corrected: the normal force is clipped at zero and its damping recalibrated
//    (beta_clipped) so the restitution is still exactly e; the spring is rotated
//    into the tangent plane with its magnitude kept; the Coulomb cap bounds the
//    whole tangential force, damping included, so gross sliding obeys the
//    rigid-body impulse theory; a separated pair forgets
//    its spring at once (LIGGGHTS keeps it until the next neighbour rebuild).
#pragma once
#include <cmath>

#include "common/vec3.hpp"
#include "sim/material.hpp"

namespace sim {

using common::Vec3;

enum class ContactLaw { Liggghts, Corrected };

// Geometry and kinematics of one contact, computed once by the caller.
struct ContactState {
  Vec3 normal;          // unit vector from j (or the wall) towards i
  double overlap;       // delta > 0
  Vec3 v_rel;           // v_i - v_j (translational)
  Vec3 w_lever;         // c_i w_i + c_j w_j, c = R - delta/2 (lever arms)
  double r_eff;         // R*
  double m_eff;         // m*
};

struct ContactForce {
  Vec3 force;       // total force on i (on j: minus this)
  Vec3 tangential;  // tangential part, for torques: T_i = -c_i n x F_t, T_j = -c_j n x F_t
};

inline constexpr double kSqrtFiveSixths = 0.91287092917527685576;

template <ContactLaw Law>
inline ContactForce hertz_history(const PairCoefficients& pc, const ContactState& s, double dt,
                                  Vec3& shear, bool update_history) {
  const Vec3& n = s.normal;
  const double sqrt_rd = std::sqrt(s.r_eff * s.overlap);
  const double kn = (4.0 / 3.0) * pc.effective_youngs * sqrt_rd;
  const double kt = 8.0 * pc.effective_shear * sqrt_rd;  // = S_t
  const double beta = (Law == ContactLaw::Liggghts) ? pc.beta : pc.beta_clipped;
  // gamma = -2 sqrt(5/6) beta sqrt(S m*) with S_n = 2 E* sqrt(R* delta) and
  // S_t = 8 G* sqrt(R* delta): both share sqrt(sqrt(R* delta) m*), one root.
  const double root = -2.0 * kSqrtFiveSixths * beta * std::sqrt(sqrt_rd * s.m_eff);
  const double gamma_n = root * pc.sqrt_two_youngs;
  const double gamma_t = root * pc.sqrt_eight_shear;

  const double vn = dot(s.v_rel, n);
  double fn = kn * s.overlap - gamma_n * vn;
  if constexpr (Law == ContactLaw::Corrected) {
    if (fn < 0.0) fn = 0.0;
  }

  // Relative tangential velocity at the contact point.
  const Vec3 vt = s.v_rel - vn * n;
  // Contact-point velocity of i relative to j: v_t + n x (c_i w_i + c_j w_j).
  const Vec3 vtr = vt + cross(n, s.w_lever);

  if (update_history) {
    if constexpr (Law == ContactLaw::Liggghts) {
      shear += vtr * dt;
      const double rsht = dot(shear, n);
      shear -= rsht * n;
    } else {
      const double mag2 = dot(shear, shear);
      const double rsht = dot(shear, n);
      shear -= rsht * n;
      const double proj2 = dot(shear, shear);
      if (proj2 > 0.0) shear *= std::sqrt(mag2 / proj2);
      shear += vtr * dt;
    }
  }

  if constexpr (Law == ContactLaw::Liggghts) {
    // The spring alone is compared with the cap; damping is added only when
    // sticking, and is not capped again (so |F_t| can exceed mu |F_n|).
    // Squares are compared, so the root is taken only on slip.
    Vec3 ft = -kt * shear;
    const double spring2 = kt * kt * dot(shear, shear);
    const double ft_cap = pc.friction * std::fabs(fn);
    if (spring2 > ft_cap * ft_cap) {
      ft *= ft_cap / std::sqrt(spring2);
      if (update_history) shear = ft * (-1.0 / kt);
    } else {
      ft -= gamma_t * vtr;
    }
    return {fn * n + ft, ft};
  } else {
    // Coulomb's limit on the whole tangential force. On slip the spring is cut
    // back to the cap (no damping); when sticking, spring + damping is capped
    // too, so |F_t| <= mu F_n always and gross sliding gets exactly mu F_n.
    Vec3 ft = -kt * shear;
    const double spring2 = kt * kt * dot(shear, shear);
    const double ft_cap = pc.friction * fn;
    if (spring2 > ft_cap * ft_cap) {
      ft *= ft_cap / std::sqrt(spring2);
      if (update_history) shear = ft * (-1.0 / kt);
    } else {
      ft -= gamma_t * vtr;
      const double ft2 = dot(ft, ft);
      if (ft2 > ft_cap * ft_cap) ft *= ft_cap / std::sqrt(ft2);
    }
    return {fn * n + ft, ft};
  }
}

}  // namespace sim
