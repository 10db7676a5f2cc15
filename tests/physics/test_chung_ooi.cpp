// Verification 3: the Chung & Ooi (2011) benchmark tests 1-7, with inputs and
// expected values in tests/data/chung_ooi_2011.yaml (sources named there).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "../support.hpp"

using namespace rigtest;

namespace {

const YAML::Node& data() {
  static const YAML::Node d = YAML::LoadFile(std::string(RIG_TEST_DATA) + "/chung_ooi_2011.yaml");
  return d;
}

// Table with one sphere material, a rigid plane material, and their pair.
struct Bench {
  sim::MaterialTable table;
  int sphere = 0, rigid = 0;
};

Bench bench(const std::string& material, double friction, double restitution) {
  Bench b;
  const YAML::Node m = data()["materials"][material];
  b.sphere = b.table.add_material({material, m["E"].as<double>(), m["nu"].as<double>(), m["rho"].as<double>()});
  b.rigid = b.table.add_material({"rigid", 1e30, m["nu"].as<double>(), 1e4});
  b.table.set_interaction(b.sphere, b.sphere, {friction, restitution});
  b.table.set_interaction(b.sphere, b.rigid, {friction, restitution});
  return b;
}

sim::DemSystem make(const Bench& b, double dt, sim::ContactLaw law = sim::ContactLaw::Liggghts) {
  sim::SimulationSettings set;
  set.timestep = dt;
  set.gravity = {0, 0, 0};
  set.law = law;
  set.max_overlap_ratio = 0.5;
  return sim::DemSystem(b.table, set);
}

ImpactResult wall_impact(sim::DemSystem& sys, double R) {
  return record_impact(
      sys, [R](const sim::DemSystem& s) { return R - s.particles().z[0]; },
      [](const sim::DemSystem& s) { return std::fabs(s.walls()[0].tally.force.z); });
}

ImpactResult oblique_wall_impact(const Bench& b, double R, Vec3 v, Vec3 w, double dt_fraction = 0.01,
                                 sim::ContactLaw law = sim::ContactLaw::Liggghts) {
  const double m = b.table.material(b.sphere).density * 4.0 / 3.0 * M_PI * R * R * R;
  const double tc = sim::hertz_contact_time(b.table.pair(b.sphere, b.rigid).effective_youngs, R, m, std::fabs(v.z));
  sim::DemSystem sys = make(b, dt_fraction * tc, law);
  sys.add_wall(plane("plane", {0, 0, 0}, {0, 0, 1}, b.rigid));
  sys.add_particle({0, 0, R * (1 + 1e-6)}, v, w, R, b.sphere);
  return wall_impact(sys, R);
}

TEST(ChungOoi, Test1ElasticImpactOfTwoIdenticalSpheres) {
  const YAML::Node t = data()["test1"];
  const double R = t["radius"].as<double>(), v = t["speed"].as<double>();
  for (const char* mat : {"glass", "limestone"}) {
    Bench b = bench(mat, 0.35, 1.0);
    const double m = b.table.material(b.sphere).density * 4.0 / 3.0 * M_PI * R * R * R;
    const double E = b.table.pair(b.sphere, b.sphere).effective_youngs;
    const double tc = sim::hertz_contact_time(E, R / 2, m / 2, 2 * v);
    sim::DemSystem sys = make(b, tc / 200);
    sys.add_particle({-R * (1 + 1e-6), 0, 0}, {v, 0, 0}, {}, R, b.sphere);
    sys.add_particle({R * (1 + 1e-6), 0, 0}, {-v, 0, 0}, {}, R, b.sphere);
    const auto r = record_impact(
        sys, [R](const sim::DemSystem& s) { return 2 * R - (s.particles().x[1] - s.particles().x[0]); },
        [](const sim::DemSystem& s) { return std::fabs(s.particles().fx[0]); });
    EXPECT_LT(relative_error(r.duration, tc), 0.005) << mat;
    EXPECT_LT(relative_error(r.max_overlap, sim::hertz_max_overlap(E, R / 2, m / 2, 2 * v)), 0.005) << mat;
    EXPECT_LT(relative_error(r.max_force, sim::hertz_max_force(E, R / 2, m / 2, 2 * v)), 0.005) << mat;
    if (std::string(mat) == "glass") {  // against the paper's figure, digitised (about 1% reading error)
      EXPECT_LT(relative_error(r.max_force, t["paper_glass"]["max_force"].as<double>()), 0.01);
      EXPECT_LT(relative_error(r.duration, t["paper_glass"]["duration"].as<double>()), 0.01);
    }
  }
}

TEST(ChungOoi, Test2ElasticImpactOnARigidPlane) {
  const YAML::Node t = data()["test2"];
  const double R = t["radius"].as<double>(), v = t["speed"].as<double>();
  for (const char* mat : {"al_alloy", "mg_alloy"}) {
    Bench b = bench(mat, 0.0, 1.0);
    const double m = b.table.material(b.sphere).density * 4.0 / 3.0 * M_PI * R * R * R;
    const double E = b.table.pair(b.sphere, b.rigid).effective_youngs;
    const auto r = oblique_wall_impact(b, R, {0, 0, -v}, {}, 0.005);
    EXPECT_LT(relative_error(r.duration, sim::hertz_contact_time(E, R, m, v)), 0.005) << mat;
    EXPECT_LT(relative_error(r.max_overlap, sim::hertz_max_overlap(E, R, m, v)), 0.005) << mat;
    EXPECT_LT(relative_error(r.max_force, sim::hertz_max_force(E, R, m, v)), 0.005) << mat;
    EXPECT_NEAR(r.v_out.z, v, 1e-4 * v) << mat;
    if (std::string(mat) == "al_alloy") {
      EXPECT_LT(relative_error(r.max_force, t["paper_al_alloy"]["max_force"].as<double>()), 0.015);
      EXPECT_LT(relative_error(r.duration, t["paper_al_alloy"]["duration"].as<double>()), 0.015);
    }
  }
}

TEST(ChungOoi, Test3NormalImpactWithRestitution) {
  const YAML::Node t = data()["test3"];
  const double R = t["radius"].as<double>(), v = t["speed"].as<double>();
  for (const auto law : {sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected})
    for (const char* mat : {"al_oxide", "cast_iron"})
      for (const auto& en : t["restitution"]) {
        const double e = en.as<double>();
        Bench b = bench(mat, 0.0, e);
        const auto r = oblique_wall_impact(b, R, {0, 0, -v}, {}, 0.01, law);
        EXPECT_NEAR(r.v_out.z / v, e, 0.005 * e) << mat << " e = " << e;
      }
}

// Test 4: gross sliding follows the rigid-body impulse theory; all angles follow
// the paper's curve within 2.5% (sliding; the digitised figure itself is 2.3% off
// the theory at 70-80 deg) and 6% (sticking and microslip, below
// 30 deg, where the paper used Mindlin-Deresiewicz theory and this law a
// Cundall-Strack spring; the largest gap is 5% for the spin at 10 deg).
TEST(ChungOoi, Test4ObliqueImpactAtConstantSpeed) {
  const YAML::Node t = data()["test4"];
  const double R = t["radius"].as<double>(), v = t["speed"].as<double>();
  const double e = t["restitution"].as<double>(), mu = t["friction"].as<double>();
  Bench b = bench("al_oxide", mu, e);
  for (const auto& row : t["paper_al_oxide"]) {
    const double theta = row[0].as<double>() * M_PI / 180.0;
    const double vt = v * std::sin(theta), vn = v * std::cos(theta);
    const auto r = oblique_wall_impact(b, R, {vt, 0, -vn}, {});
    const double et = r.v_out.x / vt;
    const double w = r.w_out.y;  // sliding along +x on a plane with normal +z spins about +y
    const double paper_et = row[1].as<double>(), paper_w = row[2].as<double>();
    std::printf("test 4, theta %4.0f: e_t %.4f (paper %.3f), w' %8.2f rad/s (paper %.1f)\n", row[0].as<double>(), et,
                paper_et, -w, paper_w);
    const double tol = row[0].as<double>() < 30 ? 0.06 : 0.025;  // digitised figure
    EXPECT_NEAR(et, paper_et, tol * paper_et) << "theta " << row[0];
    EXPECT_NEAR(-w, paper_w, tol * std::fabs(paper_w)) << "theta " << row[0];
    EXPECT_NEAR(r.v_out.z / vn, e, 0.002) << "theta " << row[0];
    if (std::tan(theta) > 3.5 * mu * (1 + e) * 1.05) {
      EXPECT_NEAR(et, 1.0 - mu * (1 + e) / std::tan(theta), 1e-3) << "theta " << row[0];
      // Lever arm R - delta/2 (as LIGGGHTS): spin about 0.1% below the rigid value.
      EXPECT_NEAR(w, 5.0 * mu * (1 + e) * vn / (2 * R), 3e-3 * std::fabs(w)) << "theta " << row[0];
    }
  }
}

// Test 5: in gross sliding the spin reaches the rigid-body value -5 (within
// 0.5%: the lever arm R - delta/2 with delta/R = 0.65% here). The paper's
// sticking branch (y2 ~ -1.25 x) is NOT reproduced: LIGGGHTS' spring uses the
// total displacement with the stiffness at the current overlap, which recovers
// less tangential energy than Mindlin's incremental law. That branch is checked
// against LIGGGHTS itself in test_liggghts_peer.cpp.
TEST(ChungOoi, Test5ObliqueImpactAtConstantNormalSpeed) {
  const YAML::Node t = data()["test5"];
  const double R = t["radius"].as<double>(), vn = t["normal_speed"].as<double>(), mu = t["friction"].as<double>();
  Bench b = bench("steel", mu, 1.0);
  for (const auto& row : t["paper_steel"]) {
    const double x = row[0].as<double>();
    const auto r = oblique_wall_impact(b, R, {x * mu * vn, 0, -vn}, {});
    const double y2 = -R * r.w_out.y / (mu * vn);
    std::printf("test 5, x %.3f: R w'/(mu vn) %.4f (paper %.3f)\n", x, y2, row[1].as<double>());
    if (x > 5.5) {
      EXPECT_NEAR(y2, -5.0, 0.025) << "gross sliding, x = " << x;
      EXPECT_NEAR(y2, row[1].as<double>(), 0.005 * std::fabs(row[1].as<double>())) << "paper, x = " << x;
    }
  }
}

// Test 6 with the corrected law: gross sliding obeys beta = x - 1. (The
// liggghts law gives up to 25% more friction impulse here, e = 0.5: its cap
// ignores the damping it adds and counts the attractive normal force; it is
// checked against LIGGGHTS itself in test_liggghts_peer.cpp.)
TEST(ChungOoi, Test6SpinningSphereOnARigidPlaneSlides) {
  const YAML::Node t = data()["test6"];
  const double R = t["radius"].as<double>(), vn = t["normal_speed"].as<double>();
  const double e = t["restitution"].as<double>(), mu = t["friction"].as<double>();
  Bench b = bench("al_alloy_33", mu, e);
  for (const auto& s : t["sliding_spins"]) {
    const double w0 = s.as<double>();
    // Spin about +y: the contact point (at -R z) moves with w x (-R z) = -R w0 x.
    const auto r = oblique_wall_impact(b, R, {0, 0, -vn}, {0, w0, 0}, 0.01, sim::ContactLaw::Corrected);
    const double contact_vt = r.v_out.x - R * r.w_out.y;  // tangential velocity of the contact point
    const double beta = contact_vt / (R * w0);            // = -(vt' + R w')/(R w0) in the paper's signs
    const double x = 3.5 * mu * (1 + e) * vn / (R * w0);
    std::printf("test 6, w0 %.1f: beta %.4f (gross sliding %.4f)\n", w0, beta, x - 1.0);
    EXPECT_NEAR(beta, x - 1.0, 2e-3) << "w0 = " << w0;
    EXPECT_NEAR(r.v_out.z / vn, e, 0.005) << "w0 = " << w0;
  }
}

TEST(ChungOoi, Test7CounterSpinningSpheresDoNotSlip) {
  const YAML::Node t = data()["test7"];
  const double R = t["radius"].as<double>(), v = t["speed"].as<double>();
  Bench b = bench("al_alloy_33", t["friction"].as<double>(), t["restitution"].as<double>());
  for (const auto& s : t["spins"]) {
    const double w0 = s.as<double>();
    const double m = b.table.material(b.sphere).density * 4.0 / 3.0 * M_PI * R * R * R;
    const double tc = sim::hertz_contact_time(b.table.pair(b.sphere, b.sphere).effective_youngs, R / 2, m / 2, 2 * v);
    sim::DemSystem sys = make(b, tc / 200);
    sys.add_particle({-R * (1 + 1e-6), 0, 0}, {v, 0, 0}, {0, 0, w0}, R, b.sphere);
    sys.add_particle({R * (1 + 1e-6), 0, 0}, {-v, 0, 0}, {0, 0, -w0}, R, b.sphere);
    const auto r = record_impact(
        sys, [R](const sim::DemSystem& s) { return 2 * R - (s.particles().x[1] - s.particles().x[0]); },
        [](const sim::DemSystem&) { return 0.0; });
    EXPECT_NEAR(r.w_out.z, w0, 1e-9 * w0) << w0;
    EXPECT_NEAR(r.w_out_1.z, -w0, 1e-9 * w0) << w0;
    EXPECT_NEAR(r.v_out.y, 0.0, 1e-9 * v) << w0;
    EXPECT_NEAR(r.v_out_1.y, 0.0, 1e-9 * v) << w0;
  }
}

}  // namespace
