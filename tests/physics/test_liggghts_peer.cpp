// Verification 7: side by side with LIGGGHTS 3.8 (the paper's engine). The
// same scenes (tests/peer/liggghts/*.in, re-run by scripts/run-liggghts-peer)
// with the `liggghts` law give the same rebound velocities and spins to
// rounding (1e-8 asserted; 0.5% was asked). Recorded peer output:
// tests/peer/liggghts/recorded/*.csv.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "../support.hpp"

using namespace rigtest;

namespace {

struct PeerState { Vec3 v, w; };

// Rows keyed by case and the second column (atom id, or the case parameter).
std::map<std::string, PeerState> read_peer(const std::string& file) {
  std::ifstream in(std::string(RIG_SOURCE_DIR) + "/tests/peer/liggghts/recorded/" + file);
  EXPECT_TRUE(in.good()) << file;
  std::map<std::string, PeerState> out;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string c, atom, cell;
    std::getline(ss, c, ',');
    std::getline(ss, atom, ',');
    double f[6];
    for (double& x : f) { std::getline(ss, cell, ','); x = std::stod(cell); }
    out[c + "/" + atom] = {{f[0], f[1], f[2]}, {f[3], f[4], f[5]}};
  }
  return out;
}

double worst_deviation = 0.0;  // largest relative deviation seen in the current test

void expect_close(const PeerState& ours, const PeerState& peer, const std::string& what) {
  worst_deviation = std::max(worst_deviation, norm(ours.v - peer.v) / norm(peer.v));
  if (norm(peer.w) > 1e-9) worst_deviation = std::max(worst_deviation, norm(ours.w - peer.w) / norm(peer.w));
  // The issue asks for 0.5%; the liggghts law reproduces the peer to rounding,
  // so the test holds it to 1e-8 (a regression guard on every quirk).
  EXPECT_LT(norm(ours.v - peer.v), 1e-8 * norm(peer.v)) << what << " velocity";
  if (norm(peer.w) > 1e-9) {
    EXPECT_LT(norm(ours.w - peer.w), 1e-8 * norm(peer.w)) << what << " spin";
  }
}

// Prints the largest deviation from LIGGGHTS when a test ends.
struct DeviationReport {
  std::string name;
  explicit DeviationReport(std::string n) : name(std::move(n)) { worst_deviation = 0.0; }
  ~DeviationReport() { std::printf("%s: largest deviation from LIGGGHTS %.2e (relative)\n", name.c_str(), worst_deviation); }
};

sim::DemSystem peer_system() {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 1e-8;
  set.gravity = {0, 0, 0};
  set.skin = 0.0005;
  return sim::DemSystem(ref.table, set);
}

TEST(LiggghtsPeer, ObliqueImpactOnTheBaseWithFriction) {
  DeviationReport report("ObliqueImpactOnTheBaseWithFriction");
  const auto peer = read_peer("oblique_wall.csv");
  Reference ref = reference_materials();
  struct Case { std::string name; double theta, wy0; };
  const std::vector<Case> cases = {{"theta5", 5, 0},   {"theta15", 15, 0}, {"theta30", 30, 0}, {"theta45", 45, 0},
                                   {"theta60", 60, 0}, {"theta75", 75, 0}, {"spin", 45, -300}};
  for (const auto& c : cases) {
    sim::DemSystem sys = peer_system();
    sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
    const double th = c.theta * M_PI / 180.0;
    sys.add_particle({0, 0, 0.00201}, {std::sin(th), 0, -std::cos(th)}, {0, c.wy0, 0}, 0.002, ref.glass);
    sys.run(20000);
    const auto& p = sys.particles();
    ASSERT_TRUE(peer.count(c.name + "/1")) << c.name;
    expect_close({p.velocity(0), p.angular_velocity(0)}, peer.at(c.name + "/1"), c.name);
  }
}

TEST(LiggghtsPeer, TwoSphereObliqueCollision) {
  DeviationReport report("TwoSphereObliqueCollision");
  const auto peer = read_peer("two_sphere.csv");
  Reference ref = reference_materials();
  struct Case { std::string name; double b, w1z; };
  for (const auto& c : std::vector<Case>{{"b1mm", 0.001, 0}, {"b2mm", 0.002, 0}, {"b3mm_spin", 0.003, 200}}) {
    sim::DemSystem sys = peer_system();
    sys.add_particle({0, 0, 0}, {}, {0, 0, c.w1z}, 0.002, ref.glass);
    sys.add_particle({-0.0041, c.b, 0}, {1, 0, 0}, {}, 0.002, ref.glass);
    sys.run(200000);
    const auto& p = sys.particles();
    for (int a = 0; a < 2; ++a) {
      const std::string key = c.name + "/" + std::to_string(a + 1);
      ASSERT_TRUE(peer.count(key)) << key;
      expect_close({p.velocity(a), p.angular_velocity(a)}, peer.at(key), key);
    }
  }
}

// Chung & Ooi tests 4-6 in LIGGGHTS (tests/peer/liggghts/chung_ooi.in): the
// sticking and microslip branches, where the paper's Mindlin-Deresiewicz curves
// are not the reference for this law, and test 6 where LIGGGHTS' friction cap
// gives more impulse than rigid-body theory. Same dt and step count as the peer.
PeerState rigid_plane_impact(double E, double nu, double rho, double R, double mu, double e, Vec3 v, Vec3 w,
                             double dt, long steps) {
  sim::MaterialTable t;
  const int s = t.add_material({"sphere", E, nu, rho});
  const int wall = t.add_material({"rigid", 1e30, nu, 1e4});
  t.set_interaction(s, s, {mu, e});
  t.set_interaction(s, wall, {mu, e});
  sim::SimulationSettings set;
  set.timestep = dt;
  set.gravity = {0, 0, 0};
  set.max_overlap_ratio = 0.5;
  sim::DemSystem sys(t, set);
  sys.add_wall(plane("plane", {0, 0, 0}, {0, 0, 1}, wall));
  sys.add_particle({0, 0, R * (1 + 1e-6)}, v, w, R, s);
  sys.run(steps);
  return {sys.particles().velocity(0), sys.particles().angular_velocity(0)};
}

TEST(LiggghtsPeer, ChungOoiTest4ObliqueImpacts) {
  DeviationReport report("ChungOoiTest4ObliqueImpacts");
  for (const auto& [key, peer] : read_peer("chung_ooi_test4.csv")) {
    const double theta = std::stod(key.substr(key.find('/') + 1)) * M_PI / 180.0;
    const PeerState ours = rigid_plane_impact(3.8e11, 0.23, 4000, 0.0025, 0.092, 0.98,
                                              {3.9 * std::sin(theta), 0, -3.9 * std::cos(theta)}, {}, 1e-9, 30000);
    expect_close(ours, peer, key);
  }
}

TEST(LiggghtsPeer, ChungOoiTest5ConstantNormalSpeed) {
  DeviationReport report("ChungOoiTest5ConstantNormalSpeed");
  for (const auto& [key, peer] : read_peer("chung_ooi_test5.csv")) {
    const double x = std::stod(key.substr(key.find('/') + 1));
    const PeerState ours = rigid_plane_impact(2.08e11, 0.3, 7850, 1e-5, 0.3, 1.0, {x * 1.5, 0, -5.0}, {}, 1e-11, 12000);
    expect_close(ours, peer, key);
  }
}

TEST(LiggghtsPeer, ChungOoiTest6SpinningSphere) {
  DeviationReport report("ChungOoiTest6SpinningSphere");
  for (const auto& [key, peer] : read_peer("chung_ooi_test6.csv")) {
    const double w0 = std::stod(key.substr(key.find('/') + 1));
    const PeerState ours = rigid_plane_impact(7.0e10, 0.33, 2700, 0.1, 0.4, 0.5, {0, 0, -0.2}, {0, w0, 0}, 5e-7, 6000);
    expect_close(ours, peer, key);
  }
}

}  // namespace
