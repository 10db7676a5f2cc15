#include "sim/dem_system.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>

#include "sim/parallel.hpp"
#include <sstream>

namespace sim {

DemSystem::DemSystem(MaterialTable materials, SimulationSettings settings)
    : materials_(std::move(materials)), settings_(settings) {
  if (!(settings_.timestep > 0.0)) throw std::invalid_argument("time step must be positive");
  settings_.threads = std::max(1, settings_.threads);
}

std::size_t DemSystem::add_particle(const Vec3& pos, const Vec3& vel, const Vec3& omega, double radius,
                                    int material) {
  if (!(radius > 0.0)) throw std::invalid_argument("particle radius must be positive");
  if (material < 0 || material >= materials_.size()) throw std::invalid_argument("unknown particle material");
  for (const Wall& w : walls_)
    if (!materials_.has_pair(material, w.material))
      throw std::invalid_argument("no interaction between the particle's material and wall " + w.name);
  for (int m : p_.material)
    if (!materials_.has_pair(material, m)) throw std::invalid_argument("no interaction between two particle materials");
  const auto id = static_cast<std::int64_t>(p_.size());
  const std::size_t i = p_.add(id, pos, vel, omega, radius, materials_.material(material).density, material);
  for (auto& s : wall_shear_) s.emplace_back();
  invalidate_neighbors();
  return i;
}

std::size_t DemSystem::add_wall(const Wall& wall) {
  for (int m : p_.material)
    if (!materials_.has_pair(m, wall.material)) throw std::invalid_argument("no interaction for wall " + wall.name);
  walls_.push_back(wall);
  wall_shear_.emplace_back(p_.size());
  wall_candidates_.emplace_back();
  wall_hits_.emplace_back();
  invalidate_neighbors();
  return walls_.size() - 1;
}

void DemSystem::rebuild_neighbors() {
  if (settings_.skin <= 0.0) {
    double rmin = 1e300;
    for (double r : p_.radius) rmin = std::min(rmin, r);
    settings_.skin = p_.size() ? 0.2 * rmin : 1e-4;
  }
  try {
    list_.build(p_, settings_.skin, settings_.threads);
  } catch (const std::runtime_error& e) {
    throw SimulationError(std::string(e.what()) + " at t = " + std::to_string(time_) + " s");
  }
  const std::size_t n = p_.size();
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    auto& cand = wall_candidates_[w];
    cand.clear();
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 nrm;
      if (walls_[w].candidate_gap(p_.position(i), p_.radius[i], settings_.skin) < settings_.skin) {
        cand.push_back(static_cast<int>(i));
      } else {
        wall_shear_[w][i] = Vec3{};  // cannot touch before the next rebuild
      }
    }
    wall_hits_[w].assign(cand.size(), WallHit{});
  }
  x_at_build_ = p_.x; y_at_build_ = p_.y; z_at_build_ = p_.z;
  need_rebuild_ = false;
  ++diag_.neighbor_rebuilds;
  diag_.neighbor_pairs = list_.pairs();
}

void DemSystem::compute_forces(bool update_history) {
  if (settings_.law == ContactLaw::Liggghts) compute_forces<ContactLaw::Liggghts>(update_history);
  else compute_forces<ContactLaw::Corrected>(update_history);
}

template <ContactLaw Law>
void DemSystem::compute_forces(bool update_history) {
  const int n = static_cast<int>(p_.size());
  const int nt = settings_.threads;
  const double dt = settings_.timestep;
  thread_buffers_.resize(nt);
  thread_max_overlap_.assign(nt, 0.0);

  // Particle-wall contact c of wall w; returns its overlap ratio. Each particle
  // appears once per wall, so a wall's loop is race-free.
  auto wall_contact = [&](std::size_t w, int c) -> double {
    const Wall& wall = walls_[w];
    const auto& cand = wall_candidates_[w];
    auto& shear_hist = wall_shear_[w];
    auto& hits = wall_hits_[w];
      const int i = cand[c];
      const double ri = p_.radius[i];
      Vec3 nrm;
      const double gap = wall.surface_gap(p_.position(i), ri, nrm);
      if (gap >= 0.0) {
        shear_hist[i] = Vec3{};
        hits[c].touching = false;
        return 0.0;
      }
      const double overlap = -gap;
      ContactState s;
      s.normal = nrm;
      s.overlap = overlap;
      s.v_rel = p_.velocity(i);
      const double ci = ri - 0.5 * overlap;
      s.w_lever = p_.angular_velocity(i) * ci;
      s.r_eff = ri;
      s.m_eff = p_.mass[i];
      const ContactForce cf =
          hertz_history<Law>(materials_.pair(p_.material[i], wall.material), s, dt, shear_hist[i], update_history);
      const Vec3 tq = cross(s.normal, cf.tangential);
      p_.fx[i] += cf.force.x; p_.fy[i] += cf.force.y; p_.fz[i] += cf.force.z;
      p_.tx[i] -= ci * tq.x; p_.ty[i] -= ci * tq.y; p_.tz[i] -= ci * tq.z;
      hits[c] = {-cf.force, p_.position(i) - nrm * (ri - 0.5 * overlap), nrm, true};
      return overlap / ri;
  };
  double wall_max_ratio = 0.0;
  // Particle-particle contacts: each thread owns a contiguous block of rows and
  // accumulates into its own buffer; buffers are summed in thread order, so the
  // result is bit-identical for a given thread count.
  int team_size = nt;
  parallel_region(nt, [&] {
    // The runtime may give fewer threads than asked (OMP_THREAD_LIMIT, nesting):
    // split the work over the team we really have.
    const int team = omp_get_num_threads();
    const int tid = omp_get_thread_num();
#pragma omp single
    team_size = team;
    std::vector<double>& buf = thread_buffers_[tid];
    buf.assign(6 * static_cast<std::size_t>(n), 0.0);
    double* bfx = buf.data();
    double* bfy = bfx + n; double* bfz = bfy + n;
    double* btx = bfz + n; double* bty = btx + n; double* btz = bty + n;
    double max_ratio = 0.0;
    int begin, end;
    thread_range(n, tid, team, begin, end);
    for (int i = begin; i < end; ++i) {
      const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], ri = p_.radius[i];
      const int mi = p_.material[i];
      for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
        const int j = list_.neighbor[k];
        const double dx = xi - p_.x[j], dy = yi - p_.y[j], dz = zi - p_.z[j];
        const double rsum = ri + p_.radius[j];
        const double r2 = dx * dx + dy * dy + dz * dz;
        list_.touching[k] = r2 < rsum * rsum;
        if (r2 >= rsum * rsum) {
          // LIGGGHTS 3.8 keeps a separated pair's spring until the next rebuild
          // (a quick re-contact resumes it); the corrected law forgets it at once.
          if constexpr (Law == ContactLaw::Corrected) list_.shear_x[k] = list_.shear_y[k] = list_.shear_z[k] = 0.0;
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
        s.r_eff = ri * rj / rsum;
        s.m_eff = p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j]);
        Vec3 shear{list_.shear_x[k], list_.shear_y[k], list_.shear_z[k]};
        const ContactForce cf = hertz_history<Law>(materials_.pair(mi, p_.material[j]), s, dt, shear, update_history);
        list_.shear_x[k] = shear.x; list_.shear_y[k] = shear.y; list_.shear_z[k] = shear.z;
        const Vec3 tq = cross(s.normal, cf.tangential);
        bfx[i] += cf.force.x; bfy[i] += cf.force.y; bfz[i] += cf.force.z;
        bfx[j] -= cf.force.x; bfy[j] -= cf.force.y; bfz[j] -= cf.force.z;
        btx[i] -= ci * tq.x; bty[i] -= ci * tq.y; btz[i] -= ci * tq.z;
        btx[j] -= cj * tq.x; bty[j] -= cj * tq.y; btz[j] -= cj * tq.z;
      }
    }
    thread_max_overlap_[tid] = max_ratio;
#pragma omp barrier
    // Fixed-order reduction, split over particles.
    const Vec3 g = settings_.gravity;
    for (int i = begin; i < end; ++i) {
      double fx = p_.mass[i] * g.x, fy = p_.mass[i] * g.y, fz = p_.mass[i] * g.z;
      double tx = 0.0, ty = 0.0, tz = 0.0;
      for (int t = 0; t < team; ++t) {
        const double* b = thread_buffers_[t].data();
        fx += b[i]; fy += b[n + i]; fz += b[2 * n + i];
        tx += b[3 * n + i]; ty += b[4 * n + i]; tz += b[5 * n + i];
      }
      p_.fx[i] = fx; p_.fy[i] = fy; p_.fz[i] = fz;
      p_.tx[i] = tx; p_.ty[i] = ty; p_.tz[i] = tz;
    }
    // Walls in the same team (no extra fork/join): after every thread's rows
    // are reduced, one wall at a time (a grain may touch two).
#pragma omp barrier
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const int nc = static_cast<int>(wall_candidates_[w].size());
#pragma omp for schedule(static) reduction(max : wall_max_ratio)
      for (int c = 0; c < nc; ++c) wall_max_ratio = std::max(wall_max_ratio, wall_contact(w, c));
    }
  });

  // Wall tallies, summed in particle order (deterministic for any thread count).
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_[w];
    const auto& cand = wall_candidates_[w];
    auto& hits = wall_hits_[w];
    const int nc = static_cast<int>(cand.size());
    WallTally& tally = walls_[w].tally;
    tally.force = Vec3{};
    tally.torque = Vec3{};
    tally.contacts = 0;
    for (auto& b : tally.bin_force) b = Vec3{};
    for (auto& b : tally.bin_normal_force) b = 0.0;
    const int nbins = static_cast<int>(tally.bin_force.size());
    for (int c = 0; c < nc; ++c) {
      const WallHit& h = hits[c];
      if (!h.touching) continue;
      tally.force += h.force;
      tally.torque += cross(h.point - wall.point, h.force);
      ++tally.contacts;
      if (nbins > 0) {
        const int b = static_cast<int>(std::floor((p_.z[cand[c]] - tally.bin_z0) / tally.bin_dz));
        if (b >= 0 && b < nbins) {
          tally.bin_force[b] += h.force;
          tally.bin_normal_force[b] -= dot(h.force, h.normal);
        }
      }
    }
  }
  double m = wall_max_ratio;
  for (int t = 0; t < team_size; ++t) m = std::max(m, thread_max_overlap_[t]);
  diag_.max_overlap_ratio = m;
  forces_valid_ = true;
  if (!(m <= settings_.max_overlap_ratio)) {  // also catches NaN
    std::ostringstream os;
    os << "excessive overlap at t = " << time_ << " s: " << m * 100.0
       << "% of the smaller radius (limit " << settings_.max_overlap_ratio * 100.0
       << "%); the time step is too large for the impact speeds or the input overlaps";
    throw SimulationError(os.str());
  }
}

void DemSystem::step() {
  if (!forces_valid_) {
    // First evaluation (as LIGGGHTS' setup): forces without advancing history.
    if (need_rebuild_) rebuild_neighbors();
    compute_forces(false);
  }
  const int n = static_cast<int>(p_.size());
  const double dt = settings_.timestep;
  const double half = 0.5 * dt;
  const int nt = settings_.threads;
  // Half kick and drift; the largest displacement since the last list build
  // is found in the same pass (it decides the rebuild).
  const double limit = 0.25 * settings_.skin * settings_.skin;
  const bool have_reference = !need_rebuild_ && x_at_build_.size() == p_.size();
  const double moved = parallel_max(n, nt, [&](int i) -> double {
    const double hm = half * p_.inv_mass[i], hi = half * p_.inv_inertia[i];
    p_.vx[i] += hm * p_.fx[i]; p_.vy[i] += hm * p_.fy[i]; p_.vz[i] += hm * p_.fz[i];
    p_.x[i] += dt * p_.vx[i]; p_.y[i] += dt * p_.vy[i]; p_.z[i] += dt * p_.vz[i];
    p_.wx[i] += hi * p_.tx[i]; p_.wy[i] += hi * p_.ty[i]; p_.wz[i] += hi * p_.tz[i];
    if (!have_reference) return 0.0;
    const double dx = p_.x[i] - x_at_build_[i], dy = p_.y[i] - y_at_build_[i], dz = p_.z[i] - z_at_build_[i];
    return dx * dx + dy * dy + dz * dz;
  });
  const bool moved_too_far = !(moved <= limit);  // NaN counts as moved
  if (need_rebuild_ || moved_too_far || !have_reference) rebuild_neighbors();
  compute_forces(true);
  parallel_for(n, nt, [&](int i) {
    const double hm = half * p_.inv_mass[i], hi = half * p_.inv_inertia[i];
    p_.vx[i] += hm * p_.fx[i]; p_.vy[i] += hm * p_.fy[i]; p_.vz[i] += hm * p_.fz[i];
    p_.wx[i] += hi * p_.tx[i]; p_.wy[i] += hi * p_.ty[i]; p_.wz[i] += hi * p_.tz[i];
  });
  time_ += dt;
  ++steps_;
}

double DemSystem::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Vec3 v = p_.velocity(i), w = p_.angular_velocity(i);
    e += 0.5 * p_.mass[i] * dot(v, v) + 0.5 * dot(w, w) / p_.inv_inertia[i];
  }
  return e;
}

double DemSystem::potential_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) e -= p_.mass[i] * dot(settings_.gravity, p_.position(i));
  return e;
}

void DemSystem::check_finite() const {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const double s = p_.x[i] + p_.y[i] + p_.z[i] + p_.vx[i] + p_.vy[i] + p_.vz[i] + p_.wx[i] + p_.wy[i] + p_.wz[i];
    if (!std::isfinite(s)) {
      std::ostringstream os;
      os << "particle " << p_.id[i] << " has a non-finite state at t = " << time_ << " s (blow-up)";
      throw SimulationError(os.str());
    }
  }
}

}  // namespace sim
