// The grain-wall contacts of a block of one wall's candidates, and that
// block's share of the wall's tally (force, torque, contacts, height bins),
// made in the same pass while the contacts are in cache.
//
// The candidates come from the list build (grains within a skin of the wall).
// A first pass finds each one's gap with the wall's own formula (a plane:
// the signed distance; the tube: R - |r_xy| - r), with no branch on the shape
// inside the loop; the touching ones then go through the wide contact law
// (wide_law.hpp). A sleeping grain's contact is frozen: its stored force still loads
// the wall.
#include <algorithm>
#include <cmath>

#include "sim/contact_law.hpp"
#include "sim/dem_system.hpp"
#include "sim/packed_rows.hpp"
#include "sim/wide_law.hpp"

namespace sim {

using namespace detail;

void DemSystem::clear_tally(WallTally& tally) {
  tally.force = Vec3{};
  tally.torque = Vec3{};
  tally.contacts = 0;
  for (auto& b : tally.bin_force) b = Vec3{};
  for (auto& b : tally.bin_normal_force) b = 0.0;
}

namespace {

// One contact's share of a tally: f is the force on the wall, at `point`,
// with `normal` from the wall into the grain whose centre is at height z.
[[gnu::always_inline]] inline void add_to_tally(TallySums& sums, WallTally& tally, const Vec3& wall_point, const Vec3& f,
                                                const Vec3& point, const Vec3& normal, double z) {
  sums.force += f;
  sums.torque += cross(point - wall_point, f);
  ++sums.contacts;
  const int nbins = static_cast<int>(tally.bin_force.size());
  if (nbins > 0) {
    const int b = static_cast<int>(std::floor((z - tally.bin_z0) / tally.bin_dz));
    if (b >= 0 && b < nbins) {
      tally.bin_force[b] += f;
      tally.bin_normal_force[b] -= dot(f, normal);
    }
  }
}

// A touching contact's hit, stored field by field, and its share of the
// tally from the values in registers: an aggregate written through a
// temporary, or a field read back right after its store, cost a
// store-forwarding stall per contact.
template <class Hit>
[[gnu::always_inline]] inline void touch(Hit& h, TallySums& sums, WallTally& tally, const Vec3& wall_point, const Vec3& f,
                                         const Vec3& point, const Vec3& normal, double z) {
  h.force = f;
  h.point = point;
  h.normal = normal;
  h.touching = true;
  h.valid = true;
  add_to_tally(sums, tally, wall_point, f, point, normal, z);
}

}  // namespace

// One contact, one at a time (no wide target; a sleeping grain's contact
// after a list build, computed once without advancing its history).
template <ContactLaw Law, bool Shortcut>
double DemSystem::wall_contact_one(std::size_t w, int c, bool update_history, double& omega2, TallySums& sums,
                                   WallTally& tally) {
  const Wall& wall = walls_[w];
  const int i = wall_grains_[w].candidates[c];
  WallHit& hit = wall_grains_[w].hits[c];
  const bool frozen = Shortcut && settings_.shortcuts.sleeping && state_[i] == static_cast<char>(GrainState::Asleep);
  const double ri = p_.radius[i];
  Vec3 nrm;
  const double gap = wall.surface_gap(p_.position(i), ri, nrm);
  if (gap >= 0.0) {
    wall_grains_[w].shear[i] = Vec3{};
    hit.touching = false;
    hit.valid = true;
    return 0.0;
  }
  const double overlap = -gap;
  ContactState s;
  s.normal = nrm;
  s.overlap = overlap;
  s.v_rel = p_.velocity(i) - wall.velocity;
  const double ci = ri - 0.5 * overlap;
  s.w_lever = p_.angular_velocity(i) * ci;
  s.r_eff = ri;
  s.m_eff = p_.mass[i];
  const PairCoefficients& pc = materials_.pair(p_.material[i], wall.material);
  const ContactForce cf = hertz_history<Law>(pc, s, last_dt_, wall_grains_[w].shear[i], update_history && !frozen);
  if (Shortcut && settings_.shortcuts.adaptive_timestep)
    omega2 = std::max(omega2, pc.step_stiffness * std::sqrt(s.r_eff * overlap) / s.m_eff);
  const Vec3 tq = cross(s.normal, cf.tangential);
  p_.fx[i] += cf.force.x; p_.fy[i] += cf.force.y; p_.fz[i] += cf.force.z;
  p_.tx[i] -= ci * tq.x; p_.ty[i] -= ci * tq.y; p_.tz[i] -= ci * tq.z;
  touch(hit, sums, tally, wall.point, -cf.force, p_.position(i) - nrm * ci, nrm, p_.z[i]);
  return overlap / ri;
}

template <ContactLaw Law, bool Shortcut>
double DemSystem::wall_contacts(std::size_t w, int cb, int ce, int tid, bool update_history, double& omega2,
                                WallTally& tally) {
  const Wall& wall = walls_[w];
  const std::vector<int>& cand = wall_grains_[w].candidates;
  std::vector<Vec3>& shear = wall_grains_[w].shear;
  std::vector<WallHit>& hits = wall_grains_[w].hits;
  const bool sleeping = Shortcut && settings_.shortcuts.sleeping;
  const char* state = state_.data();
  constexpr char kAsleep = static_cast<char>(GrainState::Asleep);
  clear_tally(tally);
  TallySums sums;
  double ratio = 0.0;
  // Frozen contacts of sleeping grains: the stored force, in the tally.
  auto frozen = [&](int c) {
    const WallHit& h = hits[c];
    if (!h.valid) return false;
    if (h.touching) add_to_tally(sums, tally, wall.point, h.force, h.point, h.normal, p_.z[cand[c]]);
    return true;
  };
  if (settings_.four_wide_contacts && wide_law_lanes() > 0) {
    WallTouchScratch& t = threads_.wall_touch[tid];
    t.start(ce - cb);
    const double* xr = packed_rows_.data();
    // The gaps, the shape's formula chosen once for the loop (surface_gap's
    // own, so a contact is found exactly as one at a time).
    auto find_gaps = [&](auto gap_of) {
      for (int c = cb; c < ce; ++c) {
        const int i = cand[c];
        if (sleeping && state[i] == kAsleep) {
          if (!frozen(c)) ratio = std::max(ratio, wall_contact_one<Law, Shortcut>(w, c, update_history, omega2, sums, tally));
          continue;
        }
        const double* g = xr + kRecord * i;
        Vec3 nrm;
        const double gap = gap_of(Vec3{g[0], g[1], g[2]}, g[3], nrm);
        if (gap >= 0.0) {
          shear[i] = Vec3{};
          hits[c].touching = false;
          hits[c].valid = true;
          continue;
        }
        t.push(c, i, nrm, -gap);
      }
    };
    if (wall.shape == WallShape::Plane) find_gaps([&](const Vec3& x, double r, Vec3& nrm) { return wall.plane_gap(x, r, nrm); });
    else find_gaps([&](const Vec3& x, double r, Vec3& nrm) { return wall.cylinder_gap(x, r, nrm); });
    const int nc = t.size;
    const bool adaptive = Shortcut && settings_.shortcuts.adaptive_timestep;
    if (nc > 0) {
      const WideWallContacts a{xr, xr + kVelocityRow, xr + kSpinRow, t.grain.data(), t.nx.data(), t.ny.data(),
                               t.nz.data(), t.overlap.data(), shear.data(), wall.velocity,
                               one_material_ >= 0 ? &materials_.pair(one_material_, wall.material) : nullptr,
                               materials_.pair_data(), materials_.pair_stride(), p_.material.data(), wall.material,
                               t.fx.data(), t.fy.data(), t.fz.data(), t.qx.data(), t.qy.data(), t.qz.data()};
      const double w2 = wide_wall_law(Law, adaptive, last_dt_, update_history, a, nc);
      if (adaptive) omega2 = std::max(omega2, w2);
    }
    for (int q = 0; q < nc; ++q) {
      const int c = t.c[q], i = t.grain[q];
      const double overlap = t.overlap[q], ri = p_.radius[i];
      const double ci = ri - 0.5 * overlap;
      p_.fx[i] += t.fx[q]; p_.fy[i] += t.fy[q]; p_.fz[i] += t.fz[q];
      p_.tx[i] -= ci * t.qx[q]; p_.ty[i] -= ci * t.qy[q]; p_.tz[i] -= ci * t.qz[q];
      const Vec3 nrm{t.nx[q], t.ny[q], t.nz[q]};
      touch(hits[c], sums, tally, wall.point, Vec3{-t.fx[q], -t.fy[q], -t.fz[q]}, p_.position(i) - nrm * ci, nrm, p_.z[i]);
      ratio = std::max(ratio, overlap / ri);
    }
  } else
  {
    for (int c = cb; c < ce; ++c) {
      if (sleeping && state[cand[c]] == kAsleep && frozen(c)) continue;
      ratio = std::max(ratio, wall_contact_one<Law, Shortcut>(w, c, update_history, omega2, sums, tally));
    }
  }
  tally.force = sums.force;
  tally.torque = sums.torque;
  tally.contacts = sums.contacts;
  return ratio;
}

template double DemSystem::wall_contacts<ContactLaw::Liggghts, false>(std::size_t, int, int, int, bool, double&, WallTally&);
template double DemSystem::wall_contacts<ContactLaw::Liggghts, true>(std::size_t, int, int, int, bool, double&, WallTally&);
template double DemSystem::wall_contacts<ContactLaw::Corrected, false>(std::size_t, int, int, int, bool, double&, WallTally&);
template double DemSystem::wall_contacts<ContactLaw::Corrected, true>(std::size_t, int, int, int, bool, double&, WallTally&);

}  // namespace sim
