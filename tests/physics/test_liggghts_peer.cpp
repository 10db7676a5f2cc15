// Verification 7: side by side with LIGGGHTS 3.8 (the paper's engine). The
// same scenes (tests/peer/liggghts/*.in, re-run by scripts/run-liggghts-peer)
// with the `liggghts` law give the same rebound velocities and spins within
// 0.5%. Recorded peer output: tests/peer/liggghts/recorded/*.csv.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "../support.hpp"

using namespace rigtest;

namespace {

struct PeerState { Vec3 v, w; };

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

void expect_close(const PeerState& ours, const PeerState& peer, const std::string& what) {
  EXPECT_LT(norm(ours.v - peer.v), 0.005 * norm(peer.v)) << what << " velocity";
  if (norm(peer.w) > 1e-9) {
    EXPECT_LT(norm(ours.w - peer.w), 0.005 * norm(peer.w)) << what << " spin";
  }
}

sim::DemSystem peer_system() {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 1e-8;
  set.gravity = {0, 0, 0};
  set.skin = 0.0005;
  return sim::DemSystem(ref.table, set);
}

TEST(LiggghtsPeer, ObliqueImpactOnTheBaseWithFriction) {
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

}  // namespace
