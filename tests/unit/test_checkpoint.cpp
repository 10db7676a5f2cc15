// Checkpoint and restart: the DEM state survives a save/load (in memory and
// through the HDF5 file) and the run continues bit for bit; a corrupt
// checkpoint is refused with a message naming the file.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "../support.hpp"
#include "formats/checkpoint_file.hpp"

using namespace rigtest;

namespace {

// The settling bed with every shortcut on (so grain states, frozen contacts and
// ballistic grains are all part of the state), plus two grains in flight.
std::unique_ptr<sim::DemSystem> make_bed(const Reference& ref, int threads = 1) {
  sim::SimulationSettings set;
  set.timestep = 5e-7;
  set.threads = threads;
  // One thread or the team, as measured (the results are the team's either
  // way): under a parallel ctest two threads on a shared core cost minutes.
  set.choose_workers = threads > 1;
  set.shortcuts.sleeping = true;
  // Loose sleep thresholds, so grains sleep within this short run.
  set.shortcuts.sleep_time = 5e-4;
  set.shortcuts.sleep_speed = 0.02;
  set.shortcuts.sleep_acceleration = 1.0;
  set.shortcuts.ballistic = true;
  set.shortcuts.adaptive_timestep = true;
  set.shortcuts.max_timestep = 1e-6;
  auto sys = std::make_unique<sim::DemSystem>(ref.table, set);
  add_static_balance_bed(*sys, ref);
  return sys;
}

void add_droppers(sim::DemSystem& sys, const Reference& ref) {
  sys.add_particle({0.001, 0.0, 0.06}, {0, 0, -1.0}, {}, kBedGrainRadius, ref.glass);
  sys.add_particle({-0.003, 0.002, 0.07}, {0, 0, -1.2}, {}, kBedGrainRadius, ref.glass);
}

std::vector<double> snapshot(const sim::DemSystem& sys) {
  const auto& p = sys.particles();
  std::vector<double> s;
  for (const auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fz})
    s.insert(s.end(), v->begin(), v->end());
  for (const auto& w : sys.walls()) s.push_back(w.tally.force.z);
  s.push_back(sys.time());
  return s;
}

namespace {
void round_trip_continues_bit_for_bit(int threads) {
  const Reference ref = reference_materials();
  auto a = make_bed(ref, threads);
  a->run(200000);  // 0.1 s: the bed settles and grains fall asleep
  add_droppers(*a, ref);
  a->run(5000);
  common::StateArchive saved;
  a->save_state(saved, "dem/");
  const std::size_t sleeping_at_save = a->diagnostics().asleep;
  const std::string file = (std::filesystem::temp_directory_path() / ("rig_ckpt_" + std::to_string(::getpid()) + ".h5")).string();
  formats::write_checkpoint(file, saved, {{"creator", "test"}});
  std::map<std::string, std::string> attrs;
  const common::StateArchive read = formats::read_checkpoint(file, &attrs);
  std::filesystem::remove(file);
  EXPECT_EQ(attrs["creator"], "test");
  a->run(30000);  // through the landing of both droppers

  // A second system built the same way (same walls, same grain count), loaded.
  auto b = make_bed(ref, threads);
  add_droppers(*b, ref);
  b->load_state(read, "dem/");
  b->run(30000);
  const auto sa = snapshot(*a), sb = snapshot(*b);
  ASSERT_EQ(sa.size(), sb.size());
  EXPECT_EQ(std::memcmp(sa.data(), sb.data(), sa.size() * sizeof(double)), 0);
  EXPECT_EQ(a->step_count(), b->step_count());
  EXPECT_GT(sleeping_at_save, 0u);  // the state really held sleeping grains
  EXPECT_GT(a->diagnostics().wakes, 0);   // and the droppers woke some
}
}  // namespace

TEST(Checkpoint, DemStateRoundTripContinuesBitForBit) { round_trip_continues_bit_for_bit(1); }

// Two threads split the grains from the list and the wall candidates, which
// the checkpoint holds: the loaded system makes the same split and continues
// bit for bit too.
TEST(Checkpoint, DemStateRoundTripContinuesBitForBitOnTwoThreads) { round_trip_continues_bit_for_bit(2); }

TEST(Checkpoint, CorruptFilesAreRefusedNamingTheFile) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_badckpt_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string junk = (dir / "junk.h5").string(), trunc = (dir / "trunc.h5").string();
  { std::ofstream(junk) << "this is not HDF5\n"; }
  common::StateArchive s;
  s.put("dem/grains/x", std::vector<double>(10000, 1.0));
  formats::write_checkpoint(trunc, s, {});
  fs::resize_file(trunc, fs::file_size(trunc) / 2);
  for (const std::string& f : {junk, trunc, (dir / "absent.h5").string(), dir.string()}) {
    try {
      (void)formats::read_checkpoint(f);
      ADD_FAILURE() << f << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  }
  // A state of another shape is refused by the loader, not silently used.
  const Reference ref = reference_materials();
  auto sys = make_bed(ref);
  EXPECT_THROW(sys->load_state(s, "dem/"), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
