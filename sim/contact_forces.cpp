// The force evaluation: every grain's weight, its grain-grain contacts (the
// pair kernel over the neighbour list) and wall contacts, and the walls'
// tallies, cut into the team's blocks (see TeamSplit) and run by the workers.
#include "sim/dem_system.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#ifdef __AVX2__
#include <immintrin.h>
#endif
#include <type_traits>

#include "sim/contact_law_x4.hpp"
#include "sim/grain_passes.hpp"
#include "sim/pair_kernel.hpp"
#include "sim/parallel.hpp"
#include "sim/simd4.hpp"

namespace sim {

using namespace detail;

void DemSystem::compute_forces(bool update_history) {
  const Shortcuts& sc = settings_.shortcuts;
  const bool shortcut = sc.sleeping || sc.adaptive_timestep;
  if (settings_.law == ContactLaw::Liggghts) {
    if (shortcut) compute_forces<ContactLaw::Liggghts, true>(update_history);
    else compute_forces<ContactLaw::Liggghts, false>(update_history);
  } else {
    if (shortcut) compute_forces<ContactLaw::Corrected, true>(update_history);
    else compute_forces<ContactLaw::Corrected, false>(update_history);
  }
}

// Shortcut = sleeping or adaptive dt: the variant that skips frozen pairs,
// raises wake requests and tracks the stiffest contact. The brute-force
// variant carries none of that in its loop.
template <ContactLaw Law, bool Shortcut>
void DemSystem::compute_forces(bool update_history) {
  const int n = static_cast<int>(p_.size());
  const int rows = static_cast<int>(list_.offset.size()) - 1;  // grains added ballistically have none yet
  const int nt = team_threads();
  const double dt = last_dt_;
  const Shortcuts& sc = settings_.shortcuts;
  const bool sleeping = Shortcut && sc.sleeping;
  const bool adaptive = Shortcut && sc.adaptive_timestep;
  const double g_mag = norm(settings_.gravity);
  const char* state = state_.data();
  constexpr char kAsleep = static_cast<char>(GrainState::Asleep);
  thread_buffers_.resize(nt);
  thread_tallies_.resize(nt);
  for (auto& t : thread_tallies_) t.resize(walls_.size());
  pair_scratch_.resize(nt);
  for (auto& ps : pair_scratch_) ps.use_wide = settings_.wide_law;
  wall_touch_.resize(nt);
  // The shortcut variant runs the four-wide kernel too: its extra duties are
  // the reference loads and the stiffest contact, which the kernel keeps, and
  // the wake tests of pairs with a sleeping grain, which rows near a sleeping
  // grain leave to the one-pair-at-a-time loop.
  const bool none_asleep = !sleeping || n == 0 || std::memchr(state, kAsleep, static_cast<std::size_t>(n)) == nullptr;
  const bool four_wide = settings_.four_wide_contacts;
  if (four_wide && !none_asleep && row_near_sleeper_epoch_ != sleep_epoch_) {
    row_near_sleeper_.assign(static_cast<std::size_t>(std::max(rows, 0)), 0);
    for (int i = 0; i < rows; ++i) {
      bool t = state[i] == kAsleep;
      for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) t |= state[list_.neighbor[k]] == kAsleep;
      row_near_sleeper_[i] = t;
    }
    row_near_sleeper_epoch_ = sleep_epoch_;
  }
  const char* near_sleeper = row_near_sleeper_.data();
  const PairCoefficients* one_kind = one_material_ >= 0 ? &materials_.pair(one_material_, one_material_) : nullptr;
  // The half kick and drift just before may have packed the rows and started
  // the packed sums at the weight (kick_drift_pack); that holds for this
  // evaluation only.
  const bool rows_packed = four_wide && rows_packed_;
  rows_packed_ = false;
  if (four_wide) {
    // A grain's x, y, z, r side by side (and vx, vy, vz, m and wx, wy, wz):
    // the contact loop reads them for a grain j anywhere in the bed, one
    // 32-byte load each instead of four scattered ones. (The w rows carry 1/m.)
    // Each block packs its share of the grains at the start of the team.
    size_packed_rows();
  }
  auto pack = [&](int b, int e) {
    pack_rows(p_.x.data() + b, p_.y.data() + b, p_.z.data() + b, p_.radius.data() + b, packed_rows_.data() + kRecord * b, e - b);
    pack_rows(p_.vx.data() + b, p_.vy.data() + b, p_.vz.data() + b, p_.mass.data() + b, packed_rows_.data() + kVelocityRow + kRecord * b, e - b);
    pack_rows(p_.wx.data() + b, p_.wy.data() + b, p_.wz.data() + b, p_.inv_mass.data() + b, packed_rows_.data() + kSpinRow + kRecord * b,
              e - b);
  };
  thread_max_overlap_.assign(nt, 0.0);
  thread_omega2_.assign(nt, 0.0);
  auto request_wake = [&](int i) { std::atomic_ref<char>(wake_[i]).store(1, std::memory_order_relaxed); };

  // Particle-particle contacts: each block owns a contiguous range of rows
  // (and their grains, see TeamSplit); what reaches other blocks' grains is
  // summed in block order, so the result is bit-identical for a given team.
  // The four-wide kernel adds into the packed sums; its grains' f and t are
  // copied out of them before the walls add theirs.
#ifdef __AVX2__
  const bool packed_sums = four_wide;
#else
  const bool packed_sums = false;
#endif
  auto packed_to_arrays = [&](int b, int e) {
    unpack_rows(packed_sums_.data(), p_.fx.data(), p_.fy.data(), p_.fz.data(), b, e);
    unpack_rows(packed_sums_.data() + kTorqueRow, p_.tx.data(), p_.ty.data(), p_.tz.data(), b, e);
  };
  // The work is cut into `team` blocks (the split, which fixes every sum's
  // order) and run by up to that many threads (the workers); a worker runs
  // blocks w, w + workers, ... So the results depend on the team alone.
  const int team = nt;
  const int team_size = team;
  // Packing uses equal shares: the split may be made again just below, and a
  // block that read it while it was rewritten would miss grains (this is
  // rare: the first evaluation, and after the grains are sorted).
  const bool repack = four_wide && !rows_packed;
  auto pack_block = [&](int tid) {
    int pb, pe;
    thread_range(n, tid, team, pb, pe);
    pack(pb, pe);
  };
  auto make_split = [&] {
    if (team > 1 && split_.team != team) split_team(team);
  };
  // Block tid's pairs and wall contacts: everything up to the seam sums.
  auto forces_block = [&](int tid) {
    // A team of one accumulates straight into the particle arrays (no buffer
    // to clear, no reduction pass); a larger team into its own grains and,
    // for the rows that reach later blocks' grains, into its buffer.
    const bool direct = team == 1;
    // f4, t4: the packed sums (see packed_sums_), for the kernel's own grains.
    struct Sums { double *fx, *fy, *fz, *tx, *ty, *tz, *f4 = nullptr, *t4 = nullptr; };
    const Sums grains{p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(),
                      packed_sums ? packed_sums_.data() : nullptr, packed_sums ? packed_sums_.data() + kTorqueRow : nullptr};
    Sums buffer = grains;
    buffer.f4 = buffer.t4 = nullptr;
    int begin = 0, end = rows, band = rows, own_end = n;
    if (!direct) {
      begin = split_.own[tid];
      end = split_.own[tid + 1];
      band = split_.band[tid];
      own_end = tid + 1 == team ? n : end;  // grains without a row (in flight) go to the last block
      // Kept zero between steps: the owners clear what they have added.
      std::vector<double>& buf = thread_buffers_[tid];
      if (buf.size() != 6 * static_cast<std::size_t>(n)) buf.assign(6 * static_cast<std::size_t>(n), 0.0);
      buffer.fx = buf.data();
      buffer.fy = buffer.fx + n; buffer.fz = buffer.fy + n;
      buffer.tx = buffer.fz + n; buffer.ty = buffer.tx + n; buffer.tz = buffer.ty + n;
    }
    // The block's own grains start at their weight (unless the kick-drift
    // pass did that, for every grain).
    if (!rows_packed) {
      const Vec3 g = settings_.gravity;
      if (packed_sums) {
        for (int i = begin; i < own_end; ++i)
          start_packed_sums(packed_sums_.data(), packed_sums_.data() + kTorqueRow, static_cast<std::size_t>(i), p_.mass[i], g);
      } else {
        for (int i = begin; i < own_end; ++i) {
          p_.fx[i] = p_.mass[i] * g.x; p_.fy[i] = p_.mass[i] * g.y; p_.fz[i] = p_.mass[i] * g.z;
          p_.tx[i] = p_.ty[i] = p_.tz[i] = 0.0;
        }
      }
    }
    double max_ratio = 0.0, omega2 = 0.0;
    // One pair at a time, with the wake tests (rows [rb, re)).
    auto scalar_rows = [&](int rb, int re, const Sums& out) {
      double *bfx = out.fx, *bfy = out.fy, *bfz = out.fz, *btx = out.tx, *bty = out.ty, *btz = out.tz;
      for (int i = rb; i < re; ++i) {
        const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], ri = p_.radius[i];
        const int mi = p_.material[i];
        const bool i_asleep = sleeping && state[i] == kAsleep;
        for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
          const int j = list_.neighbor[k];
          const bool j_asleep = sleeping && state[j] == kAsleep;
          // Two sleeping grains: the contact is frozen (force, history, flag).
          if (i_asleep && j_asleep) continue;
          const double dx = xi - p_.x[j], dy = yi - p_.y[j], dz = zi - p_.z[j];
          const double rsum = ri + p_.radius[j];
          const double r2 = dx * dx + dy * dy + dz * dz;
          const bool was_touching = list_.touching[k];
          list_.touching[k] = r2 < rsum * rsum;
          if (r2 >= rsum * rsum) {
            // LIGGGHTS 3.8 keeps a separated pair's spring until the next rebuild
            // (a quick re-contact resumes it); the corrected law forgets it at once.
            if constexpr (Law == ContactLaw::Corrected) list_.shear_x[k] = list_.shear_y[k] = list_.shear_z[k] = 0.0;
            if (sleeping) {
              // A contact that let go of a sleeping grain changes its load.
              if (was_touching && (i_asleep || j_asleep)) {
                const int q = i_asleep ? i : j;
                if (list_.normal_ref[k] > sc.wake_force * p_.mass[q] * g_mag) request_wake(q);
              }
              list_.normal_ref[k] = 0.0;
            }
            continue;
          }
          const double r = std::sqrt(r2);
          const double overlap = rsum - r;
          const double rj = p_.radius[j];
          max_ratio = std::max(max_ratio, overlap / std::min(ri, rj));
          ContactState s;
          s.normal = Vec3{dx, dy, dz} * (1.0 / r);
          s.overlap = overlap;
          s.v_rel = Vec3{p_.vx[i] - p_.vx[j], p_.vy[i] - p_.vy[j], p_.vz[i] - p_.vz[j]};
          const double ci = ri - 0.5 * overlap, cj = rj - 0.5 * overlap;
          s.w_lever = Vec3{ci * p_.wx[i] + cj * p_.wx[j], ci * p_.wy[i] + cj * p_.wy[j], ci * p_.wz[i] + cj * p_.wz[j]};
          // R* and m* from one division.
          const double mi_ = p_.mass[i], mj_ = p_.mass[j], msum = mi_ + mj_;
          const double inv = 1.0 / (rsum * msum);
          s.r_eff = ri * rj * msum * inv;
          s.m_eff = mi_ * mj_ * rsum * inv;
          Vec3 shear{list_.shear_x[k], list_.shear_y[k], list_.shear_z[k]};
          const PairCoefficients& pc = materials_.pair(mi, p_.material[j]);
          const ContactForce cf = hertz_history<Law>(pc, s, dt, shear, update_history);
          list_.shear_x[k] = shear.x; list_.shear_y[k] = shear.y; list_.shear_z[k] = shear.z;
          if constexpr (Shortcut) {
            if (adaptive) {
              const double sq = std::sqrt(s.r_eff * overlap);
              // 1/m* = 1/m_i + 1/m_j (no division)
              omega2 = std::max(omega2, pc.step_stiffness * sq *
                                            (p_.inv_mass[i] + p_.inv_mass[j]));
            }
            if (sleeping) {
              const double fn = dot(cf.force, s.normal);
              if (i_asleep || j_asleep) {
                // One side sleeps: wake it on a new contact (an impact) or a
                // load change beyond the threshold; otherwise keep the reference.
                const int q = i_asleep ? i : j;
                if (!was_touching || std::fabs(fn - list_.normal_ref[k]) > sc.wake_force * p_.mass[q] * g_mag) request_wake(q);
              } else {
                list_.normal_ref[k] = fn;
              }
            }
          }
          const Vec3 tq = cross(s.normal, cf.tangential);
          // Into the packed sums or the arrays: one set of updates either way
          // (two would let the compiler share the products and fuse none).
          double *fi[3], *fj[3], *ti[3], *tj[3];
          if (out.f4) {
            for (int c = 0; c < 3; ++c) {
              fi[c] = out.f4 + kSumRecord * i + c; fj[c] = out.f4 + kSumRecord * j + c;
              ti[c] = out.t4 + kSumRecord * i + c; tj[c] = out.t4 + kSumRecord * j + c;
            }
          } else {
            fi[0] = bfx + i; fi[1] = bfy + i; fi[2] = bfz + i; fj[0] = bfx + j; fj[1] = bfy + j; fj[2] = bfz + j;
            ti[0] = btx + i; ti[1] = bty + i; ti[2] = btz + i; tj[0] = btx + j; tj[1] = bty + j; tj[2] = btz + j;
          }
          *fi[0] += cf.force.x; *fi[1] += cf.force.y; *fi[2] += cf.force.z;
          *fj[0] -= cf.force.x; *fj[1] -= cf.force.y; *fj[2] -= cf.force.z;
          *ti[0] -= ci * tq.x; *ti[1] -= ci * tq.y; *ti[2] -= ci * tq.z;
          *tj[0] -= cj * tq.x; *tj[1] -= cj * tq.y; *tj[2] -= cj * tq.z;
        }
      }
    };
    if (four_wide) {
      auto kernel = [&](int rb, int re, const Sums& out) {
        if (re <= rb) return;
        auto run = [&](auto track) {
          return pair_contacts_block<Law, decltype(track)::value>(
              packed_rows_.data(), packed_rows_.data() + kVelocityRow, packed_rows_.data() + kSpinRow, p_.x.data(), p_.y.data(), p_.z.data(),
              p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.radius.data(),
              p_.mass.data(), p_.material.data(), list_.offset.data(), list_.row.data(), list_.neighbor.data(),
              list_.touching.data(), list_.shear_x.data(), list_.shear_y.data(), list_.shear_z.data(),
              materials_.pair_data(), materials_.pair_stride(), one_kind, out.fx, out.fy, out.fz, out.tx, out.ty, out.tz,
              out.f4, out.t4, pair_scratch_[tid],
              rb, re, dt, update_history, sleeping ? list_.normal_ref.data() : nullptr, p_.inv_mass.data(),
              omega2);
        };
        double r;
        if constexpr (Shortcut) r = run(std::true_type{});
        else r = run(std::false_type{});
        max_ratio = std::max(max_ratio, r);
      };
      auto rows_into = [&](int rb, int re, const Sums& out) {
        if (none_asleep) {
          kernel(rb, re, out);
          return;
        }
        // A few grains asleep (they fall asleep one by one while a pour goes
        // on): the rows whose entries touch a sleeping grain take the
        // one-pair-at-a-time loop with its wake tests, the runs of rows
        // between them the kernel. Rows stay in list order, and the kernel is
        // bit for bit the one-pair loop, so the sums are those of the scalar
        // loop.
        for (int r = rb; r < re;) {
          int s = r;
          while (s < re && !near_sleeper[s]) ++s;
          kernel(r, s, out);
          int t = s;
          while (t < re && near_sleeper[t]) ++t;
          scalar_rows(s, t, out);
          r = t;
        }
      };
      rows_into(begin, band, grains);
      if (packed_sums) packed_to_arrays(begin, own_end);
      rows_into(band, end, buffer);
      if (!adaptive) omega2 = 0.0;
    } else {
      scalar_rows(begin, band, grains);
      scalar_rows(band, end, buffer);
    }
    thread_max_overlap_[tid] = max_ratio;
    thread_omega2_[tid] = omega2;
    // The walls of the block's own grains (the candidates are in grain
    // order), so no two blocks add to one grain and no wall waits for another.
    double wall_ratio = 0.0, wall_w2 = 0.0;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const std::vector<int>& cand = wall_candidates_[w];
      int cb = 0, ce = static_cast<int>(cand.size());
      if (!direct) {
        cb = static_cast<int>(std::lower_bound(cand.begin(), cand.end(), begin) - cand.begin());
        ce = static_cast<int>(std::lower_bound(cand.begin(), cand.end(), own_end) - cand.begin());
      }
      // Its share of the tally is made in the same pass.
      WallTally& tally = direct ? walls_[w].tally : thread_tallies_[tid][w];
      if (!direct) {
        tally.bin_z0 = walls_[w].tally.bin_z0;
        tally.bin_dz = walls_[w].tally.bin_dz;
        tally.bin_force.resize(walls_[w].tally.bin_force.size());
        tally.bin_normal_force.resize(walls_[w].tally.bin_normal_force.size());
      }
      wall_ratio = std::max(wall_ratio, wall_contacts<Law, Shortcut>(w, cb, ce, tid, update_history, wall_w2, tally));
    }
    thread_max_overlap_[tid] = std::max(thread_max_overlap_[tid], wall_ratio);
    thread_omega2_[tid] = std::max(thread_omega2_[tid], wall_w2);
  };
  // Once every block's pairs are in: each owner adds the buffered pairs of
  // its grains, in block order (deterministic for a given team), and clears them.
  auto seam_block = [&](int tid) {
    double* const grains[6] = {p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data()};
    const int begin = split_.own[tid], own_end = tid + 1 == team ? n : split_.own[tid + 1];
    for (int t = 0; t < team; ++t) {
      const int lo = std::max(begin, split_.band[t]), hi = std::min(own_end, split_.reach[t]);
      double* b = thread_buffers_[t].data();
      for (int c = 0; c < 6; ++c) {
        double* __restrict bc = b + static_cast<std::size_t>(c) * n;
        double* __restrict fc = grains[c];
        for (int i = lo; i < hi; ++i) {
          fc[i] += bc[i];
          bc[i] = 0.0;
        }
      }
    }
  };
  const int workers = std::min(team, workers_);
  if (workers <= 1) {
    // One thread runs every block in order: the sums of a team of `team`.
    if (repack) pack(0, n);
    make_split();
    for (int b = 0; b < team; ++b) forces_block(b);
    if (team > 1)
      for (int b = 0; b < team; ++b) seam_block(b);
  } else {
    // split_team_was is read before the team, so every thread takes the same branch.
    const int split_team_was = split_.team;
    team_.run(workers, [&](int w, int nw) {
      if (repack)
        for (int b = w; b < team; b += nw) pack_block(b);
      // The split is made again after a list build (from the list alone,
      // while the others pack); the barrier after it also ends the packing.
      // Otherwise the threads go on: each reads the others' rows, which the
      // kick-drift pass wrote before this team began.
      if (repack || split_team_was != team) {
        if (w == 0) make_split();
        team_.barrier();
      }
      for (int b = w; b < team; b += nw) forces_block(b);
      team_.barrier();
      for (int b = w; b < team; b += nw) seam_block(b);
    });
  }

  // Wall tallies: a team of one summed them into the walls in candidate
  // (grain) order; a larger team's blocks summed their own grains' contacts,
  // added here in block order (deterministic for a given team).
  if (team_size > 1) {
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      WallTally& tally = walls_[w].tally;
      clear_tally(tally);
      for (int t = 0; t < team_size; ++t) {
        const WallTally& part = thread_tallies_[t][w];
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
  double m = 0.0, w2 = 0.0;
  for (int t = 0; t < team_size; ++t) { m = std::max(m, thread_max_overlap_[t]); w2 = std::max(w2, thread_omega2_[t]); }
  diag_.max_overlap_ratio = m;
  omega2_max_ = w2;
  forces_valid_ = true;
  if (!(m <= settings_.max_overlap_ratio)) throw SimulationError(describe_overlap(m));  // also catches NaN
}

}  // namespace sim
