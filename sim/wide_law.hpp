// The contact law for a batch of touching grain-grain contacts of one pair
// kind, as wide as the host allows: Google Highway compiles it for each
// x86 level (AVX-512, AVX2, ...) and picks the widest the CPU has at run
// time, so one binary uses AVX-512 where it exists. Lane by lane the
// operations of hertz_law_x4 (and so of the scalar hertz_history), in the
// same order.
#pragma once
#include <cstdint>
#include <vector>
#ifdef __AVX2__
#include <immintrin.h>
#endif

#include "sim/contact_law.hpp"
#include "sim/material.hpp"

namespace sim::detail {

// A batch staged by the pair kernel: the touching contacts of a chunk of
// rows, with their grains' packed rows (x, y, z, r at xr + 4 i; v, m at vm;
// w, 1/m at wq) and springs. The batch is padded to a whole number of the
// widest vector with copies of its last contact (`padded` entries).
struct WideLawBatch {
  // Both grains' packed rows (x, y, z, r; v, m; w, 1/m), four doubles per
  // contact side by side: loaded de-interleaved, which is far cheaper than a
  // gather per field.
  std::vector<double> xi, xj, vi, vj, wi, wj;
  std::vector<double> sx, sy, sz;  // springs in; after the law, out
  // Out: force on i, n x F_t, lever arms; and, when tracked, F . n and the
  // contact's omega^2 (stiffness / m*).
  std::vector<double> fx, fy, fz, qx, qy, qz, li, lj, fn_ref;
  int size = 0, padded = 0;
  void start(int capacity);
  void push(const double* xr, const double* vm, const double* wq, int i, int j, double s_x, double s_y, double s_z) {
    const std::size_t c = 4 * static_cast<std::size_t>(size), a = 4 * static_cast<std::size_t>(i),
                      b = 4 * static_cast<std::size_t>(j);
#ifdef __AVX2__
    // Each row is one 32-byte load and store.
    _mm256_storeu_pd(xi.data() + c, _mm256_loadu_pd(xr + a)); _mm256_storeu_pd(xj.data() + c, _mm256_loadu_pd(xr + b));
    _mm256_storeu_pd(vi.data() + c, _mm256_loadu_pd(vm + a)); _mm256_storeu_pd(vj.data() + c, _mm256_loadu_pd(vm + b));
    _mm256_storeu_pd(wi.data() + c, _mm256_loadu_pd(wq + a)); _mm256_storeu_pd(wj.data() + c, _mm256_loadu_pd(wq + b));
#else
    for (int f = 0; f < 4; ++f) {
      xi[c + f] = xr[a + f]; xj[c + f] = xr[b + f];
      vi[c + f] = vm[a + f]; vj[c + f] = vm[b + f];
      wi[c + f] = wq[a + f]; wj[c + f] = wq[b + f];
    }
#endif
    sx[size] = s_x; sy[size] = s_y; sz[size] = s_z;
    ++size;
  }
  // Pads to the vector width of the dispatched target.
  void pad();
};

struct WideLawMaxima {
  double ratio = 0.0;   // overlap / smaller radius
  double omega2 = 0.0;  // tracked only
};

// The law on batch b (its springs advanced when update_history), for pair
// kind pc; track: also F . n and the largest omega^2.
WideLawMaxima wide_law(ContactLaw law, bool track, const PairCoefficients& pc, double dt, bool update_history,
                       WideLawBatch& b);

// The instruction set wide_law runs here (e.g. "AVX3", "AVX2") and its lanes of doubles.
const char* wide_law_target();
int wide_law_lanes();

}  // namespace sim::detail
