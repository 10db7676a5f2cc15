// The parts a DemSystem is composed of, each with the state it owns: a wall's
// grains, the sleep sets, the ballistic flights, the energy guard and the
// thread schedule. The grains themselves are ParticleArrays, the pairs and
// their springs the NeighborList.
#pragma once
#include <cstdint>
#include <vector>

#include "common/units.hpp"
#include "sim/thread_team.hpp"
#include "sim/walls.hpp"
#include "sim/worker_choice.hpp"

namespace sim {

namespace detail {
// Scratch of the brute-force pair kernel, per thread: the touching entries of a
// chunk of rows. (Per-thread scratch is aligned to a cache line: two threads'
// objects side by side in a vector would share one, and each write of one
// would cost the other a transfer between cores.)
struct alignas(64) PairScratch {
  std::vector<int> k;
  void reserve(std::size_t n) {
    if (k.size() < n) k.resize(n);
  }
};
// The touching wall contacts of a thread's candidates (the wide wall law):
// candidate index, grain, normal and overlap in; force and n x F_t out. Sized
// once per wall block and written by index, so a contact costs a few stores
// and no capacity tests.
struct alignas(64) WallTouchScratch {
  std::vector<int> c, grain;
  std::vector<double> nx, ny, nz, overlap, fx, fy, fz, qx, qy, qz;
  int size = 0;
  void start(int candidates) {
    const std::size_t need = static_cast<std::size_t>(candidates);
    if (c.size() < need) {
      c.resize(need);
      grain.resize(need);
      for (auto* v : {&nx, &ny, &nz, &overlap, &fx, &fy, &fz, &qx, &qy, &qz}) v->resize(need);
    }
    size = 0;
  }
  void push(int cand, int i, const Vec3& n, double d) {
    c[size] = cand; grain[size] = i; nx[size] = n.x; ny[size] = n.y; nz[size] = n.z; overlap[size] = d;
    ++size;
  }
};
// A block's share of a wall tally's sums, kept in registers and stored once
// at the block's end (not a load and store of the tally per contact).
struct TallySums {
  Vec3 force, torque;
  int contacts = 0;
};
}  // namespace detail

// A wall's contact with one of its candidates, written by the contact loop and
// read by the tally, so the tally does not recompute the geometry.
struct WallHit {
  Vec3 force;   // exerted on the wall
  Vec3 point;   // contact point
  Vec3 normal;  // from the wall into the grain
  bool touching = false;
  bool valid = false;  // computed since the last rebuild (a sleeping grain's is reused)
};

// One wall's grains: those within the skin at the last list build (in grain
// order), every grain's tangential spring with the wall, and the candidates'
// contacts of the last force evaluation.
struct WallGrains {
  std::vector<int> candidates;
  std::vector<Vec3> shear;  // per grain
  std::vector<WallHit> hits;  // per candidate
};

// The sleep sets' bookkeeping beside the grain states (Shortcuts::sleeping).
struct SleepSets {
  std::vector<char> wake;          // wake requests raised by the contact loop
  std::vector<double> quiet_time;  // how long each awake grain has met the sleep test
  // Which list rows touch a sleeping grain (the row's grain or a neighbour),
  // for the contact pass's choice of loop. It changes only when a grain falls
  // asleep or wakes, or the list or the grains change: each of those bumps
  // epoch, and the flags are made again when their epoch is older.
  std::vector<char> row_near_sleeper;
  std::uint64_t epoch = 1, rows_epoch = 0;
  std::uint64_t count_epoch = 0;  // epoch of the diagnostics' asleep count (redone when older)
  double wake_floor = -1e300;     // see DemSystem::set_wake_floor()
};

// The grains in ballistic flight (Shortcuts::ballistic) and what decides their
// joins and the forgetting of separated springs.
struct BallisticFlight {
  std::vector<int> grains;  // indices of the grains in flight, ascending
  std::vector<char> in_list;  // per grain: in the neighbour list (not in flight)
  // Positions at the last list build or spring forget.
  std::vector<double> x_at_forget, y_at_forget, z_at_forget;
  // Scratch of check_ballistic_joins() and return_isolated_to_flight().
  std::vector<int> keep, order, entries_of_grain;
  std::vector<char> on_course;
};

// The energy guard's reference (SimulationSettings::energy_check_interval):
// the mechanical energy at the last check, plus what sources brought since.
struct EnergyGuard {
  double reference = 0.0;
  double scale = 0.0;  // kinetic + elastic energy at the last check
  bool valid = false;
  std::int64_t step = 0;  // the step of the last check
  // A source (a grain added, a moving wall's work) brings this much energy.
  void add(double joules) {
    if (valid) reference += joules;
  }
};

// How a team of two or more splits a force evaluation. Thread t owns the
// grains [own[t], own[t+1]) (the last one up to the grain count): their
// forces start at the weight (in the kick-drift pass, on the same blocks),
// and it adds its rows' pairs and its grains' wall contacts straight into
// them. The list is a half list (j > i), so only the
// rows from band[t] on reach grains of later threads: those go to its
// buffer (grains [band[t], reach[t])), which the owners add after the
// team's one barrier. The split balances list entries and wall candidates
// (the seam rows' entries weighed more), and is made from the list and the
// candidates alone (so a restart makes the same one). Without it each
// thread's buffer took all its pairs, and summing and clearing the 6N
// buffers across the cores cost as much as the contacts saved.
struct TeamSplit {
  int team = 0;  // 0: none made since the last list build or load
  std::vector<int> own, band, reach;
  std::vector<std::int64_t> cost;  // scratch: running cost of the rows
};

// The threads and what each block of the team keeps of its own.
struct ThreadSchedule {
  ThreadTeam team;  // the threads that run the passes (workers of them)
  int workers = 1;
  WorkerChoice choice;
  TeamSplit split;
  std::vector<std::vector<double>> buffers;  // per block: f and torque, 6N (zero outside a step)
  std::vector<std::vector<WallTally>> tallies;  // per block and wall: its grains' share of the tally
  std::vector<detail::WallTouchScratch> wall_touch;  // per block, for the wide wall law
  std::vector<detail::PairScratch> pair_scratch;     // per block, for the brute-force pair kernel
  std::vector<double> max_overlap;  // per block: the largest overlap ratio
  std::vector<double> omega2;       // per block: the largest contact omega^2 (adaptive dt)
};

}  // namespace sim
