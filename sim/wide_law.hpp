// The contact law for touching grain-grain contacts as wide as the host
// allows: Google Highway compiles it for each x86 level (AVX-512: eight
// contacts at once, AVX2: four) and picks the widest the CPU has at run time,
// so one binary uses AVX-512 where it exists. The grains' packed rows are
// turned into lanes in registers (no staging), and lane by lane the operations
// are those of the four-wide law (contact_law_x4.hpp) and so of the scalar
// hertz_history, in the same order, with the sums added contact by contact in
// the list's order: the same results to rounding (GCC fuses multiplies and
// adds differently in the two).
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

// The instruction set wide_law runs here (e.g. "AVX3", "AVX2") and its lanes of doubles.
const char* wide_law_target();
int wide_law_lanes();

}  // namespace sim::detail
