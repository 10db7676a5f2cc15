// The contact law for touching grain-grain and grain-wall contacts as wide as
// the host allows: Google Highway compiles it for each x86 level (AVX-512:
// eight contacts at once, AVX2: four) and picks the widest the CPU has at run
// time, so one binary uses AVX-512 where it exists. The grains' packed rows
// are turned into lanes in registers (no staging). The law is contact_law.hpp's,
// compiled for the target's lanes, and the grain-grain sums are added contact
// by contact in the list's order, as the one-at-a-time loop adds them.
#pragma once

#include "sim/contact_law.hpp"
#include "sim/material.hpp"

namespace sim::detail {

// What the wide law reads and writes (see DemSystem's packed rows and the
// neighbour list); every pointer indexes the whole system.
struct WideContacts {
  const double *xr, *vm, *wq;  // packed rows (packed_rows.hpp): x, y, z, r; vx, vy, vz, m; wx, wy, wz, 1/m
  const int *row, *nb;         // the list entry's grains
  double *sx, *sy, *sz;        // the entry's spring, in and out
  double* nref;                // F . n per entry (tracked; may be null)
  // The sums: packed (fx, fy, fz, 0 and tx, ty, tz, 0 per grain), or,
  // when f4 is null, the separate arrays.
  double *f4, *t4;
  double *fx, *fy, *fz, *tx, *ty, *tz;
  const PairCoefficients* one_kind;  // the one pair kind, or null: table[mat[i] * stride + mat[j]]
  const PairCoefficients* table;
  int stride;
  const int* mat;
};

struct WideLawMaxima {
  double ratio = 0.0;   // overlap / smaller radius
  double omega2 = 0.0;  // contact stiffness / m*, tracked only
};

// The law on the touching entries ck[0..n): forces and torques added, springs
// advanced when update_history; track: also F . n and the largest omega^2.
// ck needs room for wide_law_lanes() - 1 more entries (the last group's
// spare lanes repeat its last contact and are not added).
WideLawMaxima wide_law(ContactLaw law, bool track, double dt, bool update_history, const WideContacts& a, int* ck,
                       int n);

// What the wide wall law reads and writes: one wall's touching contacts
// 0..n, each its grain, the normal from the wall into the grain and the overlap.
struct WideWallContacts {
  const double *xr, *vm, *wq;  // packed rows, as in WideContacts
  const int* grain;
  const double *nx, *ny, *nz, *overlap;
  common::Vec3* shear;  // the wall's springs, per grain: in, and out when update_history
  common::Vec3 wall_velocity;
  const PairCoefficients* one_kind;  // the one pair kind, or null: table[mat[i] * stride + wall_material]
  const PairCoefficients* table;
  int stride;
  const int* mat;
  int wall_material;
  double *fx, *fy, *fz;  // out, per contact: the force on the grain
  double *qx, *qy, *qz;  // and n x F_t (its torque: -c n x F_t, c = r - delta/2)
};

// The law on one wall's touching contacts; returns the largest omega^2 when
// track (else 0), or -1 where no wide target exists (wide_law_lanes() == 0).
double wide_wall_law(ContactLaw law, bool track, double dt, bool update_history, const WideWallContacts& a, int n);

// The instruction set wide_law runs here (e.g. "AVX3", "AVX2") and its lanes of doubles.
const char* wide_law_target();
int wide_law_lanes();

}  // namespace sim::detail

namespace sim {
// What the contact law runs on in this process: the wide target's name and
// lanes of doubles (none: the one-contact loops), for the run's record.
struct ContactKernel {
  const char* target;
  int lanes;
};
inline ContactKernel contact_kernel() { return {detail::wide_law_target(), detail::wide_law_lanes()}; }
}  // namespace sim
