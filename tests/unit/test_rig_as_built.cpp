// The rig as the lab built it: the parts of an experiment that say which
// surface, which geometry and which hopper the grains meet.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <unistd.h>

#include "common/random.hpp"
#include "common/yaml_reader.hpp"
#include "protocols/experiment.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"
#include "rig/bed_surface.hpp"
#include "rig/geometry.hpp"
#include "rig/hanging_tube.hpp"
#include "sim/dem_system.hpp"

using namespace protocols;

namespace {

double friction_with(const Experiment& e, const sim::Wall& w) {
  return e.materials.pair(e.materials.find(e.particle_material), w.material).friction;
}

// A roughened tube changes the particle-tube friction only: with the tube
// made of the base's material, the base keeps its own friction (0.45 for
// glass on steel), the tube gets the roughness's (0.8 for P40), and the
// resolved experiment reads back with the same frictions.
TEST(RigAsBuilt, WallFrictionBelongsToTheTube) {
  const Experiment e = load_experiment_text(reference_experiment_yaml(), "reference", {"tube.material=steel", "tube.roughness=P40"});
  const std::vector<sim::Wall> walls = rig::rig_walls(e.tube, e.materials);
  ASSERT_EQ(walls.size(), 2u);
  EXPECT_EQ(walls[0].name, "base");
  EXPECT_DOUBLE_EQ(friction_with(e, walls[0]), 0.45);
  EXPECT_DOUBLE_EQ(friction_with(e, walls[1]), 0.8);
  // The surface has the tube material's elastic properties.
  EXPECT_DOUBLE_EQ(e.materials.material(walls[1].material).youngs_modulus,
                   e.materials.material(e.materials.find("steel")).youngs_modulus);
  const Experiment again = load_experiment_text(resolved_yaml(e), "resolved.yaml");
  const std::vector<sim::Wall> walls2 = rig::rig_walls(again.tube, again.materials);
  EXPECT_DOUBLE_EQ(friction_with(again, walls2[0]), 0.45);
  EXPECT_DOUBLE_EQ(friction_with(again, walls2[1]), 0.8);
  // A smooth tube uses the stated pair as it is.
  const Experiment smooth = load_experiment_text(reference_experiment_yaml(), "reference");
  const std::vector<sim::Wall> walls3 = rig::rig_walls(smooth.tube, smooth.materials);
  EXPECT_DOUBLE_EQ(friction_with(smooth, walls3[1]), 0.3);
  EXPECT_DOUBLE_EQ(friction_with(smooth, walls3[0]), 0.45);
}

// The fill height is where the packing falls to half its bulk value. A bed of
// grains whose centres are uniform up to a height H has its packing fall
// from bulk to zero over the diameter around H, symmetrically: its surface
// is H within a tenth of a diameter (the highest grain's top lies half a
// diameter above). A grain resting on the surface moves it by less than a
// twentieth of a diameter, where the highest grain's top would move by one.
TEST(RigAsBuilt, FillHeightIsWherePackingFallsToHalf) {
  const double R = 0.026, d = 0.004, r = 0.5 * d;
  for (double H : {0.016, 0.05, 0.2}) {
    SCOPED_TRACE("H " + std::to_string(H));
    sim::ParticleArrays p;
    common::Xoshiro256 rng(7);
    // Packing 0.6 up to H: N = 0.6 pi R^2 H / (pi d^3 / 6).
    const int n = static_cast<int>(0.6 * R * R * H / (d * d * d / 6.0));
    for (int i = 0; i < n; ++i) {
      const double rho = (R - r) * std::sqrt(rng.uniform()), phi = 2 * M_PI * rng.uniform();
      const double z = r + (H - r) * rng.uniform();
      p.x.push_back(rho * std::cos(phi));
      p.y.push_back(rho * std::sin(phi));
      p.z.push_back(z);
      p.radius.push_back(r);
    }
    const double h = rig::bed_surface_height(p, R);
    std::printf("  H %.3f m: surface %.4f m (%+.2f d)\n", H, h, (h - H) / d);
    EXPECT_NEAR(h, H, 0.1 * d);
    p.x.push_back(0.0);
    p.y.push_back(0.0);
    p.z.push_back(H + d);
    p.radius.push_back(r);
    EXPECT_NEAR(rig::bed_surface_height(p, R), h, 0.05 * d);
  }
}

// A pouring height above the surface that the tube cannot hold to the last
// step is said before the run, with the step from which the release is held
// at the top.
TEST(RigAsBuilt, APouringHeightTheTubeCannotKeepIsWarned) {
  const Experiment e = load_experiment_text(reference_experiment_yaml(), "reference", {"protocol.pour_height_above_surface=0.165"});
  const std::vector<std::string> w = experiment_warnings(e);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("cannot be kept from step 10 of 10"), std::string::npos) << w[0];
  const Experiment tall = load_experiment_text(reference_experiment_yaml(), "reference",
                                               {"protocol.pour_height_above_surface=0.165", "tube.length=0.6"});
  EXPECT_TRUE(experiment_warnings(tall).empty());
}

// The conical hopper's stream: grains leave through the effective opening
// D_o - k d at the speed continuity gives for the Beverloo flux, W / (rho_b
// pi (D_o - k d)^2 / 4) (0.189 m/s for the reference outlet and 4 mm beads),
// in directions within the spread angle, uniform over the opening's area;
// the point source keeps its disc and its given exit velocity.
TEST(RigAsBuilt, ConicalHopperStreamFollowsItsOutletAndFlux) {
  const Experiment e = load_experiment_text(reference_experiment_yaml(), "reference",
                                            {"hopper.kind=conical", "hopper.spread_angle=5", "protocol.flux=~"});
  const double opening = 0.0127 - 1.5 * 0.004, flux = beverloo_flux(e.hopper, 0.004);
  EXPECT_NEAR(e.flux(), flux, 1e-15);
  const HopperStream h(e.hopper, e.particle_diameter, e.flux(), 0.0);
  const double v = flux / (1500.0 * M_PI * 0.25 * opening * opening);
  EXPECT_NEAR(v, 0.58 * std::sqrt(9.81 * opening) * 4.0 / M_PI, 1e-12);
  EXPECT_NEAR(h.exit_speed(), v, 1e-12);
  EXPECT_NEAR(h.exit_speed(), 0.189, 0.001);
  EXPECT_DOUBLE_EQ(h.release_radius(), 0.5 * opening);
  common::Xoshiro256 rng(3);
  const int n = 20000;
  double rho2 = 0.0, vx = 0.0, largest_angle = 0.0, mean_cos = 0.0;
  for (int i = 0; i < n; ++i) {
    const common::Vec3 at = h.draw_position(rng), u = h.draw_velocity(rng);
    ASSERT_LE(std::hypot(at.x, at.y), 0.5 * opening);
    rho2 += (at.x * at.x + at.y * at.y) / n;
    EXPECT_NEAR(common::norm(u), v, 1e-12);
    const double c = -u.z / common::norm(u);
    mean_cos += c / n;
    largest_angle = std::max(largest_angle, std::acos(std::min(1.0, c)) * 180.0 / M_PI);
    vx += u.x / n;
  }
  EXPECT_NEAR(rho2, 0.5 * std::pow(0.5 * opening, 2), 0.02 * 0.5 * std::pow(0.5 * opening, 2));  // uniform over the area
  EXPECT_LE(largest_angle, 5.0 + 1e-9);
  EXPECT_GT(largest_angle, 4.9);
  EXPECT_NEAR(mean_cos, 0.5 * (1.0 + std::cos(5.0 * M_PI / 180.0)), 1e-4);  // uniform in solid angle
  EXPECT_NEAR(vx, 0.0, 0.01 * v);
  // The point source: its disc (the outlet radius) and its exit velocity, plus the radial release speed.
  const Experiment p = load_experiment_text(reference_experiment_yaml(), "reference", {"hopper.exit_velocity=0.5"});
  const HopperStream point(p.hopper, p.particle_diameter, p.flux(), 0.1);
  EXPECT_DOUBLE_EQ(point.release_radius(), 0.5 * 0.0127);
  const common::Vec3 u = point.draw_velocity(rng);
  EXPECT_DOUBLE_EQ(u.z, -0.5);
  EXPECT_NEAR(std::hypot(u.x, u.y), 0.1, 1e-12);
  // Each kind's keys only.
  for (const auto& [set, key] : {std::pair<std::vector<std::string>, std::string>{{"hopper.kind=conical", "hopper.exit_velocity=0.2"}, "hopper.exit_velocity"},
                                 {{"hopper.spread_angle=3"}, "hopper.spread_angle"},
                                 {{"hopper.kind=funnel"}, "hopper.kind"},
                                 {{"hopper.kind=conical", "hopper.spread_angle=50"}, "hopper.spread_angle"}}) {
    try {
      (void)load_experiment_text(reference_experiment_yaml(), "reference", set);
      ADD_FAILURE() << key << " accepted";
    } catch (const common::InputError& err) {
      EXPECT_NE(std::string(err.what()).find(key), std::string::npos) << err.what();
    }
  }
}

// A moving wall drags what rests on it: five 4 mm glass beads settled on a
// steel base, which then slides at 0.1 m/s in x. While a bead slips, the
// friction is mu m g, so it gains speed at mu g (4.41 m/s^2 for mu = 0.45),
// in the four-wide wall loop and in the one-contact law alike; a resting
// wall (velocity 0) leaves every bead where it was.
TEST(RigAsBuilt, AMovingWallDragsTheGrainsOnItAtMuG) {
  for (bool four_wide : {true, false}) {
    SCOPED_TRACE(four_wide ? "four-wide" : "one contact at a time");
    sim::MaterialTable t;
    const int glass = t.add_material({"glass", 10e9, 0.2, 2500}), steel = t.add_material({"steel", 200e9, 0.3, 7800});
    t.set_interaction(glass, glass, {0.4, 0.9});
    t.set_interaction(glass, steel, {0.45, 0.3});
    sim::SimulationSettings set;
    set.timestep = 2e-7;
    set.threads = 1;
    set.four_wide_contacts = four_wide;
    sim::DemSystem sys(t, set);
    sim::Wall base;
    base.name = "base";
    base.direction = {0, 0, 1};
    base.material = steel;
    sys.add_wall(base);
    for (int k = 0; k < 5; ++k) sys.add_particle({0.01 * k, 0, 0.002}, {0, 0, 0}, {}, 0.002, glass);
    sys.run(50000);  // 10 ms: settled on the base (restitution 0.3)
    for (std::size_t i = 0; i < 5; ++i) EXPECT_LT(std::fabs(sys.particles().vx[i]), 1e-9);
    sys.wall(0).velocity = {0.1, 0, 0};
    // From 1 to 3 ms after the wall starts (past the contact's stick-to-slip
    // onset, within the slip phase, which lasts 0.1 / (3.5 mu g) = 6.5 ms).
    sys.run(5000);
    const double t0 = sys.time();
    std::vector<double> v0(sys.particles().vx.begin(), sys.particles().vx.begin() + 5);
    sys.run(10000);
    for (std::size_t i = 0; i < 5; ++i) {
      const double a = (sys.particles().vx[i] - v0[i]) / (sys.time() - t0);
      std::printf("  bead %zu: %.4f m/s^2\n", i, a);
      EXPECT_NEAR(a, 0.45 * 9.81, 0.01 * 0.45 * 9.81) << "bead " << i;
    }
  }
}

// A small bed in a 10 mm tube: 60 beads of 2 mm thrown at the wall at random,
// fallen and settled (it leans on the tube).
sim::DemSystem settled_bed() {
  sim::MaterialTable t;
  const int glass = t.add_material({"glass", 10e9, 0.2, 2500}), steel = t.add_material({"steel", 200e9, 0.3, 7800}),
            pmma = t.add_material({"pmma", 3e9, 0.4, 1180});
  t.set_interaction(glass, glass, {0.4, 0.3});
  t.set_interaction(glass, steel, {0.45, 0.3});
  t.set_interaction(glass, pmma, {0.3, 0.3});
  sim::SimulationSettings set;
  set.timestep = 2e-7;
  set.threads = 1;
  // The one-contact loops: the comparisons below need a bed whose 5 ms are
  // insensitive to rounding (a 1e-15 m/s nudge stays below 1e-14 m). Which
  // bed 650000 steps settle into depends on the kernel's rounding, and the
  // one the wide law settles into here is not insensitive (the same nudge
  // grows to 5e-8 m, from the wide law or the one-contact one alike).
  set.four_wide_contacts = false;
  sim::DemSystem sys(t, set);
  rig::RigGeometry g;
  g.tube_diameter = 0.010;
  g.tube_length = 0.06;
  for (const sim::Wall& w : rig::rig_walls(g, t)) sys.add_wall(w);
  common::Xoshiro256 rng(11);
  for (int layer = 0; layer < 15; ++layer)
    for (int q = 0; q < 4; ++q) {
      const double a = M_PI / 2 * q + M_PI / 4 * layer + 0.3 * rng.uniform(), b = 2 * M_PI * rng.uniform();
      sys.add_particle({0.0039 * std::cos(a), 0.0039 * std::sin(a), 0.0012 + 0.0022 * layer},
                       {0.2 * std::cos(b), 0.2 * std::sin(b), 0.0}, {}, 0.001, glass);
    }
  sys.run(650000);  // 130 ms: fallen and settled
  return sys;
}

struct TubeRun {
  std::vector<double> z;  // grains' heights at the end
  double tube_energy_start = 0.0, tube_energy_end = 0.0, largest_rise = 0.0;
};

// 5 ms of the settled bed with the tube rigid, or hanging on a mount of
// `mount_hz` (no damping), set moving upward at `kick` m/s.
TubeRun hanging_run(sim::DemSystem sys, double mount_hz, bool hanging, double kick) {
  TubeRun out;
  if (!hanging) {
    sys.run(25000);
  } else {
    const rig::MountSpec m{mount_hz, 0.0, 0.4};
    rig::HangingTube tube(sys, 1, m);
    std::vector<double> st = tube.state();
    st[1] = kick * m.stiffness();  // the reading's rate: the tube's velocity times the stiffness
    tube.set_state(sys, st);
    const auto mech = [&] { return sys.kinetic_energy() + sys.potential_energy() + sys.elastic_energy() + tube.energy(); };
    out.tube_energy_start = tube.energy();
    const double e0 = mech();
    for (int k = 0; k < 25000; ++k) {
      sys.step();
      tube.after_dem_step(sys);
      if (k % 100 == 0) out.largest_rise = std::max(out.largest_rise, mech() - e0);
    }
    out.tube_energy_end = tube.energy();
  }
  out.z.assign(sys.particles().z.begin(), sys.particles().z.end());
  return out;
}

// The tube hanging on its mount, coupled both ways. Without mount damping the
// tube, set moving at 5 mm/s, rings down only through the grains' friction:
// the total energy (grains' kinetic, potential and elastic, the tube's
// kinetic and its spring's) never rises above its start by more than 1e-4 of
// the tube's energy, and the tube loses some of it to the bed. A mount stiff
// enough (400 kHz) gives the rigid tube's grains within 1e-12 m, where the
// 40 Hz tube, pushed only by the bed, moves them by far more.
TEST(RigAsBuilt, AHangingTubeBalancesEnergyAndIsRigidWhenStiff) {
  const sim::DemSystem bed = settled_bed();
  const TubeRun kicked = hanging_run(bed, 40.0, true, 0.005);
  std::printf("  40 Hz, no damping, kicked: tube energy %.4g J -> %.4g J, largest rise of the total %.3g J\n",
              kicked.tube_energy_start, kicked.tube_energy_end, kicked.largest_rise);
  EXPECT_LT(kicked.largest_rise, 1e-4 * kicked.tube_energy_start);
  EXPECT_LT(kicked.tube_energy_end, kicked.tube_energy_start);
  const TubeRun rigid = hanging_run(bed, 0.0, false, 0.0), stiff = hanging_run(bed, 4e5, true, 0.0),
                soft = hanging_run(bed, 40.0, true, 0.0);
  double d_stiff = 0.0, d_soft = 0.0;
  for (std::size_t i = 0; i < rigid.z.size(); ++i) {
    d_stiff = std::max(d_stiff, std::fabs(stiff.z[i] - rigid.z[i]));
    d_soft = std::max(d_soft, std::fabs(soft.z[i] - rigid.z[i]));
  }
  std::printf("  grains against the rigid tube after 5 ms: 400 kHz mount %.3g m, 40 Hz mount %.3g m\n", d_stiff, d_soft);
  EXPECT_LT(d_stiff, 1e-12);
  EXPECT_GT(d_soft, 100.0 * d_stiff);
}

std::string text_of(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> vtp_array(const std::string& vtp, const std::string& name) {
  const std::size_t at = vtp.find("Name=\"" + name + "\"");
  const std::size_t from = vtp.find('>', at) + 1, to = vtp.find("</DataArray>", from);
  std::stringstream ss(vtp.substr(from, to - from));
  std::vector<std::string> v;
  for (std::string x; ss >> x;) v.push_back(x);
  return v;
}

// ParaView snapshots of a step whose resting bed is fast-forwarded: the
// series is on the acquisition's clock (from the pre-record's end, where the
// DEM starts), every interval has its entry (the rest shows the frame taken
// when the bed came to rest), and a sleeping grain's contact force is its
// weight (its frozen contacts hold it), not zero.
TEST(RigAsBuilt, SnapshotsFollowTheRecordsClockAndShowSleepingGrainsLoaded) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_snap_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ASSERT_EQ(std::system((std::string(RIG_BINARY) + " run " + RIG_TEST_DATA + "/experiments/tiny.yaml -q -j 1 --out " + dir.string() +
                         " --set protocol.steps=1 --set protocol.waiting_time=10 --set outputs.snapshot_interval=0.5"
                         " --set shortcuts.sleeping=true > /dev/null 2>&1")
                            .c_str()),
            0);
  const fs::path snaps = dir / "realization_1" / "snapshots";
  const std::string pvd = text_of(snaps / "grains.pvd");
  const std::regex entry("timestep=\"([0-9.e+-]+)\" file=\"(grains_[0-9]+\\.vtp)\"");
  std::vector<double> times;
  std::vector<std::string> files;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator(); ++it) {
    times.push_back(std::stod((*it)[1]));
    files.push_back((*it)[2]);
  }
  ASSERT_GE(times.size(), 20u) << pvd;  // 10.04 s of step at 0.5 s
  EXPECT_NEAR(times.front(), 0.5, 1e-5);  // the pre-record's end: the DEM's start
  for (std::size_t k = 1; k < times.size(); ++k) EXPECT_NEAR(times[k] - times[k - 1], 0.5, 1e-5) << k;
  EXPECT_LE(times.back(), 0.5 + 0.0419 + 10.0 + 1e-6);
  std::size_t repeats = 0;
  for (std::size_t k = 1; k < files.size(); ++k) repeats += files[k] == files[k - 1];
  EXPECT_GT(repeats, 10u) << "the resting bed's entries";
  const double weight = 2500.0 * M_PI / 6.0 * std::pow(0.002, 3) * 9.81;
  std::size_t asleep = 0;
  for (const auto& name : files) {
    const std::string vtp = text_of(snaps / name);
    const auto sleeping = vtp_array(vtp, "sleeping"), force = vtp_array(vtp, "contact_force");
    ASSERT_EQ(sleeping.size(), force.size());
    for (std::size_t i = 0; i < sleeping.size(); ++i)
      if (sleeping[i] == "1") {
        ++asleep;
        EXPECT_NEAR(std::stod(force[i]), weight, 1e-6 * weight) << name << " grain " << i;
      }
  }
  EXPECT_GT(asleep, 0u);
  fs::remove_all(dir);
}

}  // namespace
