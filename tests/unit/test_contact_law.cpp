// Unit tests of the contact kernel against its closed forms.
#include <gtest/gtest.h>

#include "../support.hpp"

using namespace rigtest;
using sim::ContactLaw;

namespace {

sim::ContactState state(double overlap, Vec3 v_rel, double r_eff = 0.001, double m_eff = 4e-5) {
  sim::ContactState s;
  s.normal = {0, 0, 1};
  s.overlap = overlap;
  s.v_rel = v_rel;
  s.w_lever = {};
  s.r_eff = r_eff;
  s.m_eff = m_eff;
  return s;
}

TEST(ContactLaw, MixingMatchesTheLiggghtsFormulas) {
  Reference ref = reference_materials();
  const auto& pc = ref.table.pair(ref.glass, ref.steel);
  EXPECT_NEAR(pc.effective_youngs, 1.0 / ((1 - 0.04) / 10e9 + (1 - 0.09) / 200e9), 1.0);
  EXPECT_NEAR(pc.effective_shear, 1.0 / (2 * 1.8 * 1.2 / 10e9 + 2 * 1.7 * 1.3 / 200e9), 1.0);
  EXPECT_NEAR(pc.beta, std::log(0.8) / std::sqrt(std::log(0.8) * std::log(0.8) + M_PI * M_PI), 1e-15);
}

TEST(ContactLaw, ElasticNormalForceIsHertz) {
  Reference ref = reference_materials(true);
  const auto& pc = ref.table.pair(ref.glass, ref.glass);
  Vec3 shear;
  const double d = 1e-6, R = 0.001;
  const auto f = sim::hertz_history<ContactLaw::Liggghts>(pc, state(d, {}, R), 1e-7, shear, true);
  EXPECT_NEAR(f.force.z, 4.0 / 3.0 * pc.effective_youngs * std::sqrt(R) * std::pow(d, 1.5), 1e-12);
}

TEST(ContactLaw, DampingFollowsTheRestitutionFormula) {
  Reference ref = reference_materials();
  const auto& pc = ref.table.pair(ref.glass, ref.glass);
  Vec3 shear;
  const double d = 1e-6, R = 0.001, m = 4e-5, vn = -0.5;  // approaching
  const auto f = sim::hertz_history<ContactLaw::Liggghts>(pc, state(d, {0, 0, vn}, R, m), 1e-7, shear, true);
  const double sn = 2 * pc.effective_youngs * std::sqrt(R * d);
  const double gamma = -2 * std::sqrt(5.0 / 6.0) * pc.beta * std::sqrt(sn * m);
  EXPECT_NEAR(f.force.z, 4.0 / 3.0 * pc.effective_youngs * std::sqrt(R * d) * d - gamma * vn, 1e-9);
}

TEST(ContactLaw, LiggghtsNormalForceTurnsAttractiveCorrectedDoesNot) {
  Reference ref = reference_materials();
  const auto& pc = ref.table.pair(ref.glass, ref.glass);
  Vec3 s1, s2;
  const auto fl = sim::hertz_history<ContactLaw::Liggghts>(pc, state(1e-9, {0, 0, 1.0}), 1e-7, s1, true);
  const auto fc = sim::hertz_history<ContactLaw::Corrected>(pc, state(1e-9, {0, 0, 1.0}), 1e-7, s2, true);
  EXPECT_LT(fl.force.z, 0.0);
  EXPECT_EQ(fc.force.z, 0.0);
}

TEST(ContactLaw, TangentialSpringCapsAtCoulombWithoutDamping) {
  Reference ref = reference_materials();
  const auto& pc = ref.table.pair(ref.glass, ref.steel);
  const double d = 1e-6, R = 0.002, m = 8e-5, dt = 1e-7;
  Vec3 shear{1e-3, 0, 0};  // far beyond the cap
  const auto st = state(d, {0.3, 0, 0}, R, m);
  const auto f = sim::hertz_history<ContactLaw::Liggghts>(pc, st, dt, shear, true);
  const double kn = 4.0 / 3.0 * pc.effective_youngs * std::sqrt(R * d);
  const double kt = 8.0 * pc.effective_shear * std::sqrt(R * d);
  EXPECT_NEAR(std::fabs(f.tangential.x), pc.friction * kn * d, 1e-9);
  EXPECT_LT(f.tangential.x, 0.0);                          // opposes the displacement
  EXPECT_NEAR(shear.x, -f.tangential.x / kt, 1e-15);       // spring cut back to the cap
}

TEST(ContactLaw, StickingSpringIsStiffnessTimesDisplacementPlusDamping) {
  Reference ref = reference_materials();
  const auto& pc = ref.table.pair(ref.glass, ref.steel);
  const double d = 1e-6, R = 0.002, m = 8e-5, dt = 1e-7, vt = 1e-3;
  Vec3 shear{1e-9, 0, 0};
  const auto f = sim::hertz_history<ContactLaw::Liggghts>(pc, state(d, {vt, 0, 0}, R, m), dt, shear, true);
  const double st = 8.0 * pc.effective_shear * std::sqrt(R * d);
  const double gt = -2 * std::sqrt(5.0 / 6.0) * pc.beta * std::sqrt(st * m);
  EXPECT_NEAR(shear.x, 1e-9 + vt * dt, 1e-20);
  EXPECT_NEAR(f.tangential.x, -st * shear.x - gt * vt, 1e-12);
}

// When the normal turns, LIGGGHTS projects the spring (it shrinks); the
// corrected law rotates it (its length is kept).
TEST(ContactLaw, SpringRotationKeepsMagnitudeOnlyInTheCorrectedLaw) {
  Reference ref = reference_materials();
  const auto& pc = ref.table.pair(ref.glass, ref.steel);
  auto st = state(1e-6, {}, 0.002, 8e-5);
  const double a = 0.1;
  st.normal = {std::sin(a), 0, std::cos(a)};
  Vec3 s_l{1e-8, 0, 0}, s_c{1e-8, 0, 0};
  sim::hertz_history<ContactLaw::Liggghts>(pc, st, 1e-7, s_l, true);
  sim::hertz_history<ContactLaw::Corrected>(pc, st, 1e-7, s_c, true);
  EXPECT_NEAR(norm(s_l), 1e-8 * std::cos(a), 1e-20);
  EXPECT_NEAR(norm(s_c), 1e-8, 1e-20);
  EXPECT_NEAR(dot(s_c, st.normal), 0.0, 1e-22);
}

// An oblique, frictional, spinning pair collision conserves linear and
// angular momentum (about the origin, spins included): the normal force acts
// along the line of centres and both lever arms (R - delta/2) end at the same
// contact point. Fails for a wrong torque sign or lever arm.
TEST(ContactLaw, PairCollisionConservesMomentumAndAngularMomentum) {
  for (auto law : {ContactLaw::Liggghts, ContactLaw::Corrected}) {
    Reference ref = reference_materials();
    sim::SimulationSettings set;
    set.timestep = 2e-8;
    set.gravity = {0, 0, 0};
    set.law = law;
    sim::DemSystem sys(ref.table, set);
    sys.add_particle({0, 0, 0}, {0.3, 0, 0}, {0, 0, 150}, 0.002, ref.glass);
    sys.add_particle({0.0031, 0.0016, 0.0004}, {-0.6, 0.1, 0}, {40, -20, 0}, 0.0015, ref.glass);
    auto momentum = [&](Vec3& p, Vec3& l) {
      const auto& q = sys.particles();
      p = l = Vec3{};
      for (std::size_t i = 0; i < q.size(); ++i) {
        p += q.velocity(i) * q.mass[i];
        l += cross(q.position(i), q.velocity(i) * q.mass[i]) + q.angular_velocity(i) * (1.0 / q.inv_inertia[i]);
      }
    };
    Vec3 p0, l0, p1, l1;
    momentum(p0, l0);
    for (int k = 0; k < 20000; ++k) sys.step();
    momentum(p1, l1);
    EXPECT_LT(norm(p1 - p0), 1e-12 * norm(p0));
    EXPECT_LT(norm(l1 - l0), 1e-9 * norm(l0));
    // ... and the collision did exchange spin (a real test of the torques).
    EXPECT_GT(std::fabs(sys.particles().wz[0] - 150.0), 1.0);
  }
}

}  // namespace

namespace {

// The height-resolved wall tally: bins add up to the total, and each grain's
// force lands in the bin of its centre height.
TEST(WallTally, HeightBinsAddUpToTheTotal) {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 5e-7;
  sim::DemSystem sys(ref.table, set);
  sim::Wall tube = cylinder("tube", 0.006, ref.pmma);
  tube.enable_height_bins(0.0, 0.004, 10);
  sys.add_wall(tube);
  // Three grains pressed against the tube at three heights, pushed outwards.
  const double zs[3] = {0.003, 0.011, 0.0115};
  for (int k = 0; k < 3; ++k) {
    const double a = 2.1 * k;
    sys.add_particle({0.00401 * std::cos(a), 0.00401 * std::sin(a), zs[k]}, {0.2 * std::cos(a), 0.2 * std::sin(a), 0}, {},
                     0.002, ref.glass);
  }
  for (int s = 0; s < 5; ++s) sys.step();  // well inside the ~20 us contacts
  const auto& t = sys.walls()[0].tally;
  Vec3 sum;
  for (const auto& b : t.bin_force) sum += b;
  EXPECT_EQ(t.contacts, 3);
  EXPECT_NEAR(sum.x, t.force.x, 1e-12);
  EXPECT_NEAR(sum.y, t.force.y, 1e-12);
  EXPECT_NEAR(sum.z, t.force.z, 1e-12);
  EXPECT_GT(norm(t.bin_force[0]), 0.0);  // z = 3 mm
  EXPECT_GT(norm(t.bin_force[2]), 0.0);  // z = 11 and 11.5 mm
  EXPECT_EQ(norm(t.bin_force[1]), 0.0);
  // The radial (normal) force per bin is the outward push: positive, and for
  // bin 0 (one grain, pushed outwards along its own radius) the horizontal
  // force magnitude.
  EXPECT_GT(t.bin_normal_force[0], 0.0);
  EXPECT_NEAR(t.bin_normal_force[0], std::hypot(t.bin_force[0].x, t.bin_force[0].y), 1e-9 * t.bin_normal_force[0]);
  EXPECT_EQ(t.bin_normal_force[1], 0.0);
}

}  // namespace
