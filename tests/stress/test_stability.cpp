// Stress suite, fast part (CI): pushes the integrator on single impacts and
// small beds and prints where it breaks. Outcomes: "stable" (the physics within
// tolerance), "flagged" (stopped with a SimulationError: the guard worked),
// "blew up" (a wrong or non-finite state that was not flagged, a defect).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <cstdio>
#include <string>

#include "../support.hpp"

using namespace rigtest;

namespace {

struct Outcome {
  std::string what;       // stable | flagged | blew up
  double restitution = 0; // measured normal restitution
  double max_overlap = 0; // of the radius
  double energy_gain = 0; // (E_after - E_before) / E_before
  std::string message;
};

// Outcomes: "stable" (restitution within 2%), "inaccurate" (finite, no
// energy gained, but the restitution off), "flagged" (stopped by a guard),
// "blew up" (energy gained or a non-finite state, unflagged).
// A glass grain (R = 2 mm) hitting a plane of `wall` head-on at v, with dt =
// factor * the stable bound for that speed.
Outcome impact(double factor, double v, double youngs, double restitution, bool steel_base = true) {
  sim::MaterialTable t;
  const int g = t.add_material({"grain", youngs, 0.2, 2500});
  const int s = t.add_material({"steel", 200e9, 0.3, 7800});
  t.set_interaction(g, g, {0.4, restitution});
  t.set_interaction(g, s, {0.45, restitution});
  const double R = 0.002;
  const int wall = steel_base ? s : g;
  const sim::TimestepBound b = sim::timestep_bound(t, {{g, R}}, {wall}, v);
  sim::SimulationSettings set;
  set.gravity = {0, 0, 0};
  set.timestep = factor * b.stable;
  Outcome o;
  try {
    sim::DemSystem sys(t, set);
    sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, wall));
    sys.add_particle({0, 0, R + 2 * v * set.timestep + 1e-9}, {0, 0, -v}, {}, R, g);
    const double e0 = sys.kinetic_energy();
    for (long k = 0; k < 2000000; ++k) {
      sys.step();
      o.max_overlap = std::max(o.max_overlap, (R - sys.particles().z[0]) / R);
      if (sys.particles().vz[0] > 0 && sys.particles().z[0] > R + 1e-6) break;
    }
    sys.check_finite();
    sys.check_energy();  // the guard, as a run makes it every 1000 steps
    o.restitution = sys.particles().vz[0] / v;
    o.energy_gain = (sys.kinetic_energy() - e0) / e0;
    const bool ok = std::isfinite(o.restitution) && std::fabs(o.restitution - restitution) < 0.02 * restitution + 1e-3;
    const bool gained = !std::isfinite(o.energy_gain) || o.energy_gain > 1e-3;
    o.what = ok && !gained ? "stable" : gained ? "blew up" : "inaccurate";
  } catch (const sim::SimulationError& e) {
    o.what = "flagged";
    o.message = e.what();
  }
  return o;
}

void print(const char* label, const Outcome& o) {
  std::printf("  %-44s %-8s e = %8.5f  max overlap %7.4f R  energy gain %+9.2e  %s\n", label, o.what.c_str(), o.restitution,
              o.max_overlap, o.energy_gain, o.message.substr(0, 400).c_str());
}

// Time step from 0.1x to 8x the computed bound at 5 m/s on the stiffest pair
// (grain-steel, 200 GPa): stable up to the bound. Beyond it the integrator
// loses accuracy and at 8x gains energy, which the energy guard flags (the
// overlap guard does not see it). Input files cannot set a step above the
// bound (they are refused) and the adaptive step never exceeds it.
TEST(Stress, TimestepAroundTheBoundAtFiveMetresPerSecond) {
  std::printf("case                                         outcome\n");
  for (double f : {0.1, 0.5, 1.0, 1.5, 2.0, 4.0, 8.0}) {
    char label[64];
    std::snprintf(label, sizeof label, "dt = %.1f x bound, 5 m/s on steel", f);
    const Outcome o = impact(f, 5.0, 10e9, 0.8);
    print(label, o);
    if (f <= 1.0) {
      EXPECT_EQ(o.what, "stable") << label;
      EXPECT_LT(o.energy_gain, 0.0) << label;  // a damped impact loses energy
    }
    // The energy guard flags the step that gains energy (8x: the real limit
    // lies between 4x and 8x the bound); nothing blows up unflagged.
    EXPECT_NE(o.what, "blew up") << label;
    if (f >= 8.0) {
      EXPECT_EQ(o.what, "flagged") << label;
      EXPECT_NE(o.message.find("energy rose"), std::string::npos) << o.message;
    }
  }
}

// Soft to stiff grains (1e7 to 1e11 Pa) at 1 m/s at their own bound, and
// restitution from 0.05 to 1.
TEST(Stress, StiffnessAndRestitutionRanges) {
  for (double E : {1e7, 1e8, 1e9, 1e10, 1e11}) {
    char label[64];
    std::snprintf(label, sizeof label, "E = %.0e Pa, 1 m/s, dt = 0.5 bound", E);
    const Outcome o = impact(0.5, 1.0, E, 0.8, false);
    print(label, o);
    EXPECT_NE(o.what, "blew up") << label;
    // Soft grains overlap deeply: either accurate or flagged by the guard.
    if (E >= 1e9) {
      EXPECT_EQ(o.what, "stable") << label;
    }
  }
  // Heavily damped contacts need a finer step than the Hertz/Rayleigh bound:
  // e = 0.05 at half the bound rebounds 8% low, at a tenth of it within 2%.
  for (double e : {0.05, 0.2, 0.5, 0.9, 1.0}) {
    for (double f : {0.5, 0.1}) {
      if (f < 0.5 && e > 0.05) continue;
      char label[64];
      std::snprintf(label, sizeof label, "e = %.2f, 1 m/s on steel, dt = %.1f bound", e, f);
      const Outcome o = impact(f, 1.0, 10e9, e);
      print(label, o);
      if (e >= 0.2 || f <= 0.1) {
        EXPECT_EQ(o.what, "stable") << label;
      }
      EXPECT_NE(o.what, "blew up") << label;
      EXPECT_LT(o.energy_gain, e < 1.0 ? 0.0 : 1e-3) << label;  // elastic: Verlet's error on one impact, 1e-4
    }
  }
}

// Friction 0 to 1.5 on an oblique 45 degree impact: no energy gain, the
// tangential speed never grows, the spin stays bounded by rolling.
TEST(Stress, FrictionRangeOnObliqueImpacts) {
  for (double mu : {0.0, 0.3, 0.8, 1.5}) {
    Reference ref = reference_materials();
    ref.table.set_interaction(ref.glass, ref.steel, {mu, 0.8});
    sim::SimulationSettings set;
    set.gravity = {0, 0, 0};
    const double R = 0.002, v = 2.0;
    set.timestep = sim::timestep_bound(ref.table, {{ref.glass, R}}, {ref.steel}, v).recommended;
    sim::DemSystem sys(ref.table, set);
    sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
    sys.add_particle({0, 0, R + 1e-6}, {v / std::sqrt(2.0), 0, -v / std::sqrt(2.0)}, {}, R, ref.glass);
    const double e0 = sys.kinetic_energy();
    while (!(sys.particles().vz[0] > 0 && sys.particles().z[0] > R + 1e-6)) sys.step();
    const double gain = (sys.kinetic_energy() - e0) / e0;
    const double vt = sys.particles().vx[0], w = sys.particles().wy[0];
    std::printf("  mu = %.1f: v_t %.4f -> %.4f m/s, spin %.1f rad/s (rolling %.1f), energy %+.3e\n", mu, v / std::sqrt(2.0), vt,
                w, vt / R, gain);
    EXPECT_LT(gain, 1e-9);
    EXPECT_LE(std::fabs(vt), v / std::sqrt(2.0) + 1e-12);
    EXPECT_LE(std::fabs(w) * R, v / std::sqrt(2.0) + 1e-9);
  }
}

// Two grains inserted with an initial overlap: up to the guard's 10% of the
// radius they push apart with the stored elastic energy (no more); beyond it
// the run stops naming the cause.
TEST(Stress, InitialOverlapsPushApartOrAreFlagged) {
  for (double ratio : {0.01, 0.05, 0.09, 0.12}) {
    Reference ref = reference_materials(true);
    sim::SimulationSettings set;
    set.gravity = {0, 0, 0};
    const double R = 0.002;
    set.timestep = sim::timestep_bound(ref.table, {{ref.glass, R}}, {}, 3.0).recommended;
    sim::DemSystem sys(ref.table, set);
    const double d = 2 * R - ratio * R;
    sys.add_particle({-0.5 * d, 0, 0}, {}, {}, R, ref.glass);
    sys.add_particle({0.5 * d, 0, 0}, {}, {}, R, ref.glass);
    std::string outcome = "stable";
    double speed = 0.0;
    try {
      for (int k = 0; k < 200000 && sys.particles().x[1] - sys.particles().x[0] < 2 * R + 1e-6; ++k) sys.step();
      speed = sys.particles().vx[1] - sys.particles().vx[0];
    } catch (const sim::SimulationError& e) {
      outcome = std::string("flagged: ") + e.what();
    }
    // Elastic energy of a Hertz overlap: 8/15 E* sqrt(R*) delta^(5/2), turned into relative motion.
    const auto& pc = ref.table.pair(ref.glass, ref.glass);
    const double delta = ratio * R, m = sys.particles().mass[0];
    const double energy = 8.0 / 15.0 * pc.effective_youngs * std::sqrt(0.5 * R) * std::pow(delta, 2.5);
    const double expected = 2.0 * std::sqrt(energy / m);  // both grains: E = 2 * (m v^2 / 2), relative speed 2 v
    std::printf("  initial overlap %.2f R: %s, separation speed %.4f m/s (elastic energy gives %.4f)\n", ratio,
                outcome.substr(0, 100).c_str(), speed, expected);
    if (ratio < 0.1) {
      EXPECT_EQ(outcome, "stable");
      EXPECT_NEAR(speed, expected, 0.01 * expected);
    } else {
      EXPECT_NE(outcome.find("overlap"), std::string::npos) << outcome;
    }
  }
}

// A grain resting in the corner of the tube wall and the base, in the rig's
// 0.5 mm gap geometry: 2e5 steps without creep or energy gain.
TEST(Stress, GrainRestingInTheWallBaseCornerDoesNotCreep) {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.gravity = {0, 0, -9.81};
  const double R = 0.002, tube_r = 0.026;
  set.timestep = sim::timestep_bound(ref.table, {{ref.glass, R}}, {ref.steel, ref.pmma}, 1.0).recommended;
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  sim::Wall tube = cylinder("tube", tube_r, ref.pmma);
  tube.axial_min = 0.0005;
  sys.add_wall(tube);
  // At rest, touching the wall and the base without overlap.
  sys.add_particle({tube_r - R, 0, R}, {}, {}, R, ref.glass);
  for (int k = 0; k < 100000; ++k) sys.step();
  const common::Vec3 x0 = sys.particles().position(0);
  const double ke0 = sys.kinetic_energy();
  for (int k = 0; k < 200000; ++k) sys.step();
  const common::Vec3 x1 = sys.particles().position(0);
  const double weight = sys.particles().mass[0] * 9.81;
  std::printf("  corner grain: drift %.3e m over %.3f s, KE %.3e -> %.3e J, base %.6f W, wall %.6f W\n", common::norm(x1 - x0),
              200000 * set.timestep, ke0, sys.kinetic_energy(), -sys.walls()[0].tally.force.z / weight,
              sys.walls()[1].tally.force.z / weight);
  EXPECT_LT(common::norm(x1 - x0), 1e-9);
  EXPECT_LE(sys.kinetic_energy(), ke0 + 1e-15);
  EXPECT_NEAR(-sys.walls()[0].tally.force.z - sys.walls()[1].tally.force.z, weight, 1e-6 * weight);
}

// The long part (bench/stress/run_stress.sh, not CI): a resting bed of 150
// beads in the gap geometry for 10^7 steps of 5e-7 s (5 s). Printed: the
// creep of the wall force (its range over the run, against the wall
// sensor's 0.001 kg resolution), the balance of base + wall against the bed's
// weight, and the mechanical energy's drift (it may only fall). The energy
// guard runs every 1000 steps throughout.
TEST(Stress, DISABLED_RestingBedForTenMillionSteps) {
  const Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 5e-7;
  sim::DemSystem sys(ref.table, set);
  add_static_balance_bed(sys, ref);
  double weight = 0.0;
  for (double m : sys.particles().mass) weight += m * 9.81;
  sys.run(1000000);  // settle: 0.5 s
  const long steps = 10000000, every = 100000;
  std::vector<double> wall, balance;
  const double e0 = sys.kinetic_energy() + sys.potential_energy() + sys.elastic_energy();
  double e_max = e0;
  for (long k = 0; k < steps; k += every) {
    sys.run(every);
    const double w = sys.walls()[1].tally.force.z, base = -sys.walls()[0].tally.force.z;
    wall.push_back(w);
    balance.push_back((base - w - weight) / weight);
    e_max = std::max(e_max, sys.kinetic_energy() + sys.potential_energy() + sys.elastic_energy());
  }
  const double e1 = sys.kinetic_energy() + sys.potential_energy() + sys.elastic_energy();
  const double bead_scale = weight * kBedGrainRadius;  // the bed's weight times a grain radius
  // Over the whole run and over its second half (creep once settled).
  auto range = [](const std::vector<double>& v, std::size_t from) {
    const auto [lo, hi] = std::minmax_element(v.begin() + from, v.end());
    return *hi - *lo;
  };
  auto worst = [](const std::vector<double>& v, std::size_t from) {
    double m = 0.0;
    for (std::size_t i = from; i < v.size(); ++i) m = std::max(m, std::fabs(v[i]));
    return m;
  };
  const std::size_t half = wall.size() / 2;
  std::printf("resting bed, %ld steps of %.1e s after 0.5 s of settling:\n", steps, set.timestep);
  std::printf("  wall force %+.4e N at the start of the run, %+.4e N at its middle, %+.4e N at its end\n", wall.front(), wall[half],
              wall.back());
  std::printf("  wall force range: whole run %.2e kg, second half %.2e kg (sensor resolution 1e-3 kg)\n", range(wall, 0) / 9.81,
              range(wall, half) / 9.81);
  std::printf("  |base - wall - weight| / weight: worst %.2e over the whole run, %.2e over the second half\n", worst(balance, 0),
              worst(balance, half));
  std::printf("  energy change %+.3e J = %+.2e W R; largest rise above the start %+.2e W R; KE at the end %.2e J\n", e1 - e0,
              (e1 - e0) / bead_scale, (e_max - e0) / bead_scale, sys.kinetic_energy());
  EXPECT_LT(range(wall, half) / 9.81, 1e-4);  // creep once settled: a tenth of the sensor resolution
  EXPECT_LT(worst(balance, half), 1e-3);
  EXPECT_LE(e_max - e0, 1e-6 * bead_scale);     // no energy gain
}

}  // namespace
