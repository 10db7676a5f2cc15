// The force evaluation: every grain's weight, its grain-grain contacts (the
// pair kernel over the neighbour list) and wall contacts, and the walls'
// tallies, cut into the team's blocks (see TeamSplit) and run by the workers.
//
// ForcePass is one evaluation, in stages: prepare (scratch, the rows near a
// sleeping grain, the packed rows), the blocks (each its pairs, then its
// grains' wall contacts), the seams (what a block added to later blocks'
// grains), the walls' tallies, and the checks.
#include "sim/dem_system.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "sim/contact_law.hpp"
#include "sim/grain_passes.hpp"
#include "sim/pair_kernel.hpp"
#include "sim/parallel.hpp"

namespace sim {

using namespace detail;

namespace {
// Where a block's pair forces go: the force and torque arrays, and, for the
// wide kernel's own grains, the packed sums (see packed_sums_).
struct BlockSums {
  double *fx, *fy, *fz, *tx, *ty, *tz, *f4 = nullptr, *t4 = nullptr;
};
constexpr char kAsleep = static_cast<char>(GrainState::Asleep);
}  // namespace

// Shortcut = sleeping or adaptive dt: the variant that skips frozen pairs,
// raises wake requests and tracks the stiffest contact. The brute-force
// variant carries none of that in its loop.
template <ContactLaw Law, bool Shortcut>
class ForcePass {
 public:
  ForcePass(DemSystem& s, bool update_history)
      : s_(s), p_(s.p_), update_history_(update_history), n_(static_cast<int>(p_.size())),
        rows_(static_cast<int>(s.list_.offset.size()) - 1),  // grains added ballistically have none yet
        team_(s.team_threads()), dt_(s.last_dt_), g_mag_(norm(s.settings_.gravity)),
        sleeping_(Shortcut && s.settings_.shortcuts.sleeping), adaptive_(Shortcut && s.settings_.shortcuts.adaptive_timestep),
        four_wide_(s.settings_.four_wide_contacts), state_(s.state_.data()) {}

  void run() {
    prepare();
    run_blocks();
    reduce_tallies();
    finish();
  }

 private:
  DemSystem& s_;
  ParticleArrays& p_;
  const bool update_history_;
  const int n_, rows_, team_;
  const double dt_, g_mag_;
  const bool sleeping_, adaptive_, four_wide_;
  const char* const state_;
  bool none_asleep_ = true, rows_packed_ = false, packed_sums_ = false, repack_ = false;
  const PairCoefficients* one_kind_ = nullptr;

  void prepare() {
    s_.threads_.buffers.resize(team_);
    s_.threads_.tallies.resize(team_);
    for (auto& t : s_.threads_.tallies) t.resize(s_.walls_.size());
    s_.threads_.pair_scratch.resize(team_);
    s_.threads_.wall_touch.resize(team_);
    // The shortcut variant runs the wide kernel too: its extra duties are
    // the reference loads and the stiffest contact, which the kernel keeps,
    // and the wake tests of pairs with a sleeping grain, which rows near a
    // sleeping grain leave to the one-pair-at-a-time loop.
    none_asleep_ = !sleeping_ || n_ == 0 || std::memchr(state_, kAsleep, static_cast<std::size_t>(n_)) == nullptr;
    if (four_wide_ && !none_asleep_ && s_.sleep_.rows_epoch != s_.sleep_.epoch) mark_rows_near_sleepers();
    one_kind_ = s_.one_material_ >= 0 ? &s_.materials_.pair(s_.one_material_, s_.one_material_) : nullptr;
    // The half kick and drift just before may have packed the rows and
    // started the packed sums at the weight (kick_drift_pack); that holds for
    // this evaluation only.
    rows_packed_ = four_wide_ && s_.rows_packed_;
    s_.rows_packed_ = false;
    // A grain's x, y, z, r side by side (and vx, vy, vz, m and wx, wy, wz):
    // the contact loop reads them for a grain j anywhere in the bed, one
    // 32-byte load each instead of four scattered ones. (The w rows carry
    // 1/m.) Each block packs its share of the grains at the start of the team.
    if (four_wide_) s_.size_packed_rows();
#ifdef __AVX2__
    packed_sums_ = four_wide_;
#endif
    // Packing uses equal shares: the split may be made again in the team,
    // and a block that read it while it was rewritten would miss grains
    // (rare: the first evaluation, and after the grains are sorted).
    repack_ = four_wide_ && !rows_packed_;
    s_.threads_.max_overlap.assign(team_, 0.0);
    s_.threads_.omega2.assign(team_, 0.0);
  }

  void mark_rows_near_sleepers() {
    const NeighborList& list = s_.list_;
    s_.sleep_.row_near_sleeper.assign(static_cast<std::size_t>(std::max(rows_, 0)), 0);
    for (int i = 0; i < rows_; ++i) {
      bool t = state_[i] == kAsleep;
      for (int k = list.offset[i]; k < list.offset[i + 1]; ++k) t |= state_[list.neighbor[k]] == kAsleep;
      s_.sleep_.row_near_sleeper[i] = t;
    }
    s_.sleep_.rows_epoch = s_.sleep_.epoch;
  }

  void pack(int b, int e) {
    double* rows = s_.packed_rows_.data();
    pack_rows(p_.x.data() + b, p_.y.data() + b, p_.z.data() + b, p_.radius.data() + b, rows + kRecord * b, e - b);
    pack_rows(p_.vx.data() + b, p_.vy.data() + b, p_.vz.data() + b, p_.mass.data() + b, rows + kVelocityRow + kRecord * b, e - b);
    pack_rows(p_.wx.data() + b, p_.wy.data() + b, p_.wz.data() + b, p_.inv_mass.data() + b, rows + kSpinRow + kRecord * b,
              e - b);
  }

  void make_split() {
    if (team_ > 1 && s_.threads_.split.team != team_) s_.split_team(team_);
  }

  // The work is cut into team_ blocks (the split, which fixes every sum's
  // order) and run by up to that many threads (the workers); a worker runs
  // blocks w, w + workers, ... So the results depend on the team alone.
  void run_blocks() {
    const int workers = std::min(team_, s_.threads_.workers);
    if (workers <= 1) {
      // One thread runs every block in order: the sums of a team of team_.
      if (repack_) pack(0, n_);
      make_split();
      for (int b = 0; b < team_; ++b) block(b);
      if (team_ > 1)
        for (int b = 0; b < team_; ++b) seam(b);
      return;
    }
    // split_team_was is read before the team, so every thread takes the same branch.
    const int split_team_was = s_.threads_.split.team;
    s_.threads_.team.run(workers, [&](int w, int nw) {
      if (repack_)
        for (int b = w; b < team_; b += nw) {
          int pb, pe;
          thread_range(n_, b, team_, pb, pe);
          pack(pb, pe);
        }
      // The split is made again after a list build (from the list alone,
      // while the others pack); the barrier after it also ends the packing.
      // Otherwise the threads go on: each reads the others' rows, which the
      // kick-drift pass wrote before this team began.
      if (repack_ || split_team_was != team_) {
        if (w == 0) make_split();
        s_.threads_.team.barrier();
      }
      for (int b = w; b < team_; b += nw) block(b);
      s_.threads_.team.barrier();
      for (int b = w; b < team_; b += nw) seam(b);
    });
  }

  // Block tid's pairs and wall contacts: everything up to the seam sums. A
  // team of one accumulates straight into the particle arrays (no buffer to
  // clear, no reduction pass); a larger team into its own grains and, for the
  // rows that reach later blocks' grains, into its buffer.
  void block(int tid) {
    const bool direct = team_ == 1;
    const BlockSums grains{p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(),
                           packed_sums_ ? s_.packed_sums_.data() : nullptr,
                           packed_sums_ ? s_.packed_sums_.data() + kTorqueRow : nullptr};
    BlockSums buffer = grains;
    buffer.f4 = buffer.t4 = nullptr;
    int begin = 0, end = rows_, band = rows_, own_end = n_;
    if (!direct) {
      begin = s_.threads_.split.own[tid];
      end = s_.threads_.split.own[tid + 1];
      band = s_.threads_.split.band[tid];
      own_end = tid + 1 == team_ ? n_ : end;  // grains without a row (in flight) go to the last block
      // Kept zero between steps: the owners clear what they have added.
      std::vector<double>& buf = s_.threads_.buffers[tid];
      if (buf.size() != 6 * static_cast<std::size_t>(n_)) buf.assign(6 * static_cast<std::size_t>(n_), 0.0);
      buffer.fx = buf.data();
      buffer.fy = buffer.fx + n_; buffer.fz = buffer.fy + n_;
      buffer.tx = buffer.fz + n_; buffer.ty = buffer.tx + n_; buffer.tz = buffer.ty + n_;
    }
    // The block's own grains start at their weight (unless the kick-drift
    // pass did that, for every grain).
    if (!rows_packed_) start_at_weight(begin, own_end);
    double max_ratio = 0.0, omega2 = 0.0;
    if (four_wide_) {
      pair_rows(tid, begin, band, grains, max_ratio, omega2);
      // The wide kernel's grains' f and t out of the packed sums, before the walls add theirs.
      if (packed_sums_) {
        unpack_rows(s_.packed_sums_.data(), p_.fx.data(), p_.fy.data(), p_.fz.data(), begin, own_end);
        unpack_rows(s_.packed_sums_.data() + kTorqueRow, p_.tx.data(), p_.ty.data(), p_.tz.data(), begin, own_end);
      }
      pair_rows(tid, band, end, buffer, max_ratio, omega2);
      if (!adaptive_) omega2 = 0.0;
    } else {
      one_pair_rows(begin, band, grains, max_ratio, omega2);
      one_pair_rows(band, end, buffer, max_ratio, omega2);
    }
    s_.threads_.max_overlap[tid] = max_ratio;
    s_.threads_.omega2[tid] = omega2;
    walls(tid, begin, own_end, direct);
  }

  void start_at_weight(int begin, int own_end) {
    const Vec3 g = s_.settings_.gravity;
    if (packed_sums_) {
      for (int i = begin; i < own_end; ++i)
        start_packed_sums(s_.packed_sums_.data(), s_.packed_sums_.data() + kTorqueRow, static_cast<std::size_t>(i),
                          p_.mass[i], g);
      return;
    }
    for (int i = begin; i < own_end; ++i) {
      p_.fx[i] = p_.mass[i] * g.x; p_.fy[i] = p_.mass[i] * g.y; p_.fz[i] = p_.mass[i] * g.z;
      p_.tx[i] = p_.ty[i] = p_.tz[i] = 0.0;
    }
  }

  // Rows [rb, re) through the wide kernel. With a few grains asleep (they fall
  // asleep one by one while a pour goes on) the rows whose entries touch a
  // sleeping grain take the one-pair loop with its wake tests, the runs of
  // rows between them the kernel; rows stay in list order.
  void pair_rows(int tid, int rb, int re, const BlockSums& out, double& max_ratio, double& omega2) {
    if (none_asleep_) {
      kernel_rows(tid, rb, re, out, max_ratio, omega2);
      return;
    }
    const char* near = s_.sleep_.row_near_sleeper.data();
    for (int r = rb; r < re;) {
      int a = r;
      while (a < re && !near[a]) ++a;
      kernel_rows(tid, r, a, out, max_ratio, omega2);
      int b = a;
      while (b < re && near[b]) ++b;
      one_pair_rows(a, b, out, max_ratio, omega2);
      r = b;
    }
  }

  void kernel_rows(int tid, int rb, int re, const BlockSums& out, double& max_ratio, double& omega2) {
    if (re <= rb) return;
    NeighborList& list = s_.list_;
    const double* rows = s_.packed_rows_.data();
    const double r = pair_contacts_block<Law, Shortcut>(
        rows, rows + kVelocityRow, rows + kSpinRow, p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(),
        p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.radius.data(), p_.mass.data(), p_.material.data(),
        list.offset.data(), list.row.data(), list.neighbor.data(), list.touching.data(), list.shear_x.data(),
        list.shear_y.data(), list.shear_z.data(), s_.materials_.pair_data(), s_.materials_.pair_stride(), one_kind_, out.fx,
        out.fy, out.fz, out.tx, out.ty, out.tz, out.f4, out.t4, s_.threads_.pair_scratch[tid], rb, re, dt_, update_history_,
        sleeping_ ? list.normal_ref.data() : nullptr, p_.inv_mass.data(), omega2);
    max_ratio = std::max(max_ratio, r);
  }

  // Rows [rb, re) one pair at a time, with the wake tests.
  void one_pair_rows(int rb, int re, const BlockSums& out, double& max_ratio, double& omega2) {
    NeighborList& list = s_.list_;
    for (int i = rb; i < re; ++i) {
      const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], ri = p_.radius[i];
      const bool i_asleep = sleeping_ && state_[i] == kAsleep;
      for (int k = list.offset[i]; k < list.offset[i + 1]; ++k) {
        const int j = list.neighbor[k];
        const bool j_asleep = sleeping_ && state_[j] == kAsleep;
        // Two sleeping grains: the contact is frozen (force, history, flag).
        if (i_asleep && j_asleep) continue;
        const double dx = xi - p_.x[j], dy = yi - p_.y[j], dz = zi - p_.z[j];
        const double rsum = ri + p_.radius[j];
        const bool was_touching = list.touching[k];
        const bool touching = dx * dx + dy * dy + dz * dz < rsum * rsum;
        list.touching[k] = touching;
        if (touching) one_pair(i, j, k, i_asleep, j_asleep, was_touching, out, max_ratio, omega2);
        else separated(i, j, k, i_asleep, j_asleep, was_touching);
      }
    }
  }

  void request_wake(int i) { std::atomic_ref<char>(s_.sleep_.wake[i]).store(1, std::memory_order_relaxed); }

  // LIGGGHTS 3.8 keeps a separated pair's spring until the next rebuild (a
  // quick re-contact resumes it); the corrected law forgets it at once.
  void separated(int i, int j, int k, bool i_asleep, bool j_asleep, bool was_touching) {
    NeighborList& list = s_.list_;
    if constexpr (Law == ContactLaw::Corrected) list.shear_x[k] = list.shear_y[k] = list.shear_z[k] = 0.0;
    if (!sleeping_) return;
    // A contact that let go of a sleeping grain changes its load.
    if (was_touching && (i_asleep || j_asleep)) {
      const int q = i_asleep ? i : j;
      if (list.normal_ref[k] > s_.settings_.shortcuts.wake_force * p_.mass[q] * g_mag_) request_wake(q);
    }
    list.normal_ref[k] = 0.0;
  }

  void one_pair(int i, int j, int k, bool i_asleep, bool j_asleep, bool was_touching, const BlockSums& out,
                double& max_ratio, double& omega2) {
    NeighborList& list = s_.list_;
    using L = ScalarLanes;
    auto lanes = [&](int q) {
      return GrainLanes<L>{p_.x[q],  p_.y[q],    p_.z[q],  p_.radius[q], p_.vx[q], p_.vy[q],
                           p_.vz[q], p_.mass[q], p_.wx[q], p_.wy[q],     p_.wz[q], p_.inv_mass[q]};
    };
    const PairGeometry<L> g = pair_geometry(lanes(i), lanes(j));
    max_ratio = std::max(max_ratio, g.ratio);
    const PairCoefficients& pc = s_.materials_.pair(p_.material[i], p_.material[j]);
    const LawOutput<L> o = hertz_law<Law, L>(law_coefficients<Law, L>(pc), g.in, dt_, list.shear_x[k], list.shear_y[k],
                                             list.shear_z[k], update_history_);
    const double nx = g.in.nx, ny = g.in.ny, nz = g.in.nz, ci = g.li, cj = g.lj;
    if constexpr (Shortcut) {
      // 1/m* = 1/m_i + 1/m_j (no division)
      if (adaptive_) omega2 = std::max(omega2, pc.step_stiffness * o.sqrt_rd * (p_.inv_mass[i] + p_.inv_mass[j]));
      if (sleeping_) {
        const double fn = o.fx * nx + o.fy * ny + o.fz * nz;
        if (i_asleep || j_asleep) {
          // One side sleeps: wake it on a new contact (an impact) or a load
          // change beyond the threshold; otherwise keep the reference.
          const int q = i_asleep ? i : j;
          if (!was_touching || std::fabs(fn - list.normal_ref[k]) > s_.settings_.shortcuts.wake_force * p_.mass[q] * g_mag_)
            request_wake(q);
        } else {
          list.normal_ref[k] = fn;
        }
      }
    }
    const Vec3 force{o.fx, o.fy, o.fz};
    const Vec3 tq{ny * o.tz - nz * o.ty, nz * o.tx - nx * o.tz, nx * o.ty - ny * o.tx};  // n x F_t
    // Into the packed sums or the arrays: one set of updates either way (two
    // would let the compiler share the products and fuse none).
    double *fi[3], *fj[3], *ti[3], *tj[3];
    if (out.f4) {
      for (int c = 0; c < 3; ++c) {
        fi[c] = out.f4 + kSumRecord * i + c; fj[c] = out.f4 + kSumRecord * j + c;
        ti[c] = out.t4 + kSumRecord * i + c; tj[c] = out.t4 + kSumRecord * j + c;
      }
    } else {
      fi[0] = out.fx + i; fi[1] = out.fy + i; fi[2] = out.fz + i; fj[0] = out.fx + j; fj[1] = out.fy + j; fj[2] = out.fz + j;
      ti[0] = out.tx + i; ti[1] = out.ty + i; ti[2] = out.tz + i; tj[0] = out.tx + j; tj[1] = out.ty + j; tj[2] = out.tz + j;
    }
    *fi[0] += force.x; *fi[1] += force.y; *fi[2] += force.z;
    *fj[0] -= force.x; *fj[1] -= force.y; *fj[2] -= force.z;
    *ti[0] -= ci * tq.x; *ti[1] -= ci * tq.y; *ti[2] -= ci * tq.z;
    *tj[0] -= cj * tq.x; *tj[1] -= cj * tq.y; *tj[2] -= cj * tq.z;
  }

  // The walls of the block's own grains (the candidates are in grain order),
  // so no two blocks add to one grain and no wall waits for another; each
  // block's share of a tally is made in the same pass.
  void walls(int tid, int begin, int own_end, bool direct) {
    double wall_ratio = 0.0, wall_w2 = 0.0;
    for (std::size_t w = 0; w < s_.walls_.size(); ++w) {
      const std::vector<int>& cand = s_.wall_grains_[w].candidates;
      int cb = 0, ce = static_cast<int>(cand.size());
      if (!direct) {
        cb = static_cast<int>(std::lower_bound(cand.begin(), cand.end(), begin) - cand.begin());
        ce = static_cast<int>(std::lower_bound(cand.begin(), cand.end(), own_end) - cand.begin());
      }
      WallTally& whole = s_.walls_[w].tally;
      WallTally& tally = direct ? whole : s_.threads_.tallies[tid][w];
      if (!direct) {
        tally.bin_z0 = whole.bin_z0;
        tally.bin_dz = whole.bin_dz;
        tally.bin_force.resize(whole.bin_force.size());
        tally.bin_normal_force.resize(whole.bin_normal_force.size());
      }
      wall_ratio = std::max(wall_ratio, s_.wall_contacts<Law, Shortcut>(w, cb, ce, tid, update_history_, wall_w2, tally));
    }
    s_.threads_.max_overlap[tid] = std::max(s_.threads_.max_overlap[tid], wall_ratio);
    s_.threads_.omega2[tid] = std::max(s_.threads_.omega2[tid], wall_w2);
  }

  // Once every block's pairs are in: each owner adds the buffered pairs of
  // its grains, in block order (deterministic for a given team), and clears them.
  void seam(int tid) {
    double* const grains[6] = {p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data()};
    const int begin = s_.threads_.split.own[tid], own_end = tid + 1 == team_ ? n_ : s_.threads_.split.own[tid + 1];
    for (int t = 0; t < team_; ++t) {
      const int lo = std::max(begin, s_.threads_.split.band[t]), hi = std::min(own_end, s_.threads_.split.reach[t]);
      double* b = s_.threads_.buffers[t].data();
      for (int c = 0; c < 6; ++c) {
        double* __restrict bc = b + static_cast<std::size_t>(c) * n_;
        double* __restrict fc = grains[c];
        for (int i = lo; i < hi; ++i) {
          fc[i] += bc[i];
          bc[i] = 0.0;
        }
      }
    }
  }

  // A team of one summed the tallies into the walls in candidate (grain)
  // order; a larger team's blocks summed their own grains' contacts, added
  // here in block order (deterministic for a given team).
  void reduce_tallies() {
    if (team_ <= 1) return;
    for (std::size_t w = 0; w < s_.walls_.size(); ++w) {
      WallTally& tally = s_.walls_[w].tally;
      DemSystem::clear_tally(tally);
      for (int t = 0; t < team_; ++t) {
        const WallTally& part = s_.threads_.tallies[t][w];
        tally.force += part.force;
        tally.torque += part.torque;
        tally.contacts += part.contacts;
        for (std::size_t b = 0; b < tally.bin_force.size(); ++b) {
          tally.bin_force[b] += part.bin_force[b];
          tally.bin_normal_force[b] += part.bin_normal_force[b];
        }
      }
    }
  }

  void finish() {
    double m = 0.0, w2 = 0.0;
    for (int t = 0; t < team_; ++t) {
      m = std::max(m, s_.threads_.max_overlap[t]);
      w2 = std::max(w2, s_.threads_.omega2[t]);
    }
    s_.diag_.max_overlap_ratio = m;
    s_.omega2_max_ = w2;
    s_.forces_valid_ = true;
    if (!(m <= s_.settings_.max_overlap_ratio)) throw SimulationError(s_.describe_overlap(m));  // also catches NaN
  }
};

void DemSystem::compute_forces(bool update_history) {
  const Shortcuts& sc = settings_.shortcuts;
  const bool shortcut = sc.sleeping || sc.adaptive_timestep;
  if (settings_.law == ContactLaw::Liggghts) {
    if (shortcut) ForcePass<ContactLaw::Liggghts, true>(*this, update_history).run();
    else ForcePass<ContactLaw::Liggghts, false>(*this, update_history).run();
  } else {
    if (shortcut) ForcePass<ContactLaw::Corrected, true>(*this, update_history).run();
    else ForcePass<ContactLaw::Corrected, false>(*this, update_history).run();
  }
}

}  // namespace sim
