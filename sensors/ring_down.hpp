// The ring-down of a load path's mount, for `rig calibrate`: its natural
// frequency and damping ratio from the free decays after several pours,
// fitted together, with their standard errors.
#pragma once
#include <cstddef>
#include <vector>

namespace sensors {

struct RingDownFit {
  double frequency_hz = 0.0;  // undamped natural frequency
  double damping_ratio = 0.0;
  double frequency_se = 0.0, damping_se = 0.0;  // standard errors, from the fit's curvature and residual
  double noise_sd = 0.0;      // residual standard deviation (record units)
  std::vector<double> amplitudes;  // each window's initial ring amplitude (record units)
  bool found = false;              // both parameters determined to better than 50 %
  // fit_free_decays: each parameter's error widened by the Birge ratio of the
  // decays' scatter (1 when within their errors) and, when widened, by the
  // Student factor for that ratio's few degrees of freedom.
  double frequency_widening = 1.0, damping_widening = 1.0;
  double student_factor = 1.0;
  int scatter_dof = 0;             // decays compared, less one
};

// The Student t point that holds as much as one standard error does for a
// normal (0.8413), with `dof` degrees of freedom: 1.84 for 1, 1.32 for 2.
double one_sigma_student(int dof);

// One decay per window [begin, end) of x (a pour's end onwards): each window
// is level + slope t + e^{-sigma t} (A cos w t + B sin w t) + the mains lines
// (harmonics of mains_hz; none when 0), with its own level, slope, amplitude,
// phase and hum, and w and sigma shared by all. The frequency starts at each
// of the three strongest peaks above 2 Hz (away from the mains lines) of the
// windows' summed spectra; w and sigma are then found by a pattern search on
// the total squared residual, the linear terms solved exactly at each trial
// (variable projection), and the best of the three kept. The standard errors treat the residual as white,
// which it nearly is near the mount's mode.
// The free decays of a path's record x after its pours, located from x
// itself: a decay starts where the last impact of a pour rang the mount,
// and only after it is the response free. Per range [a, b) (a step, pour
// included) it is the last rise of the ring's envelope (x less its 40 ms
// moving average, RMS over 25 ms) to at least min_snr times the envelope's
// quiet level (its median over [0, quiet_end)) whose envelope falls to twice
// that level inside the range (a range that ends as the next pour begins
// holds that pour's first impacts); the decay runs until then, at most
// max_seconds. A range with no such rise gives no window.
struct FreeDecays {
  std::vector<std::pair<std::size_t, std::size_t>> windows;
  std::vector<double> snr;  // each window's starting envelope over the quiet level
  std::vector<double> fit_ratio;  // start_after_last_impact: each window's residual variance over the noise's
  double quiet_level = 0.0;
  double best_snr = 0.0;    // the largest rise found in any range (below min_snr: no window)
};
FreeDecays locate_free_decays(const std::vector<double>& x, const std::vector<std::pair<std::size_t, std::size_t>>& ranges,
                              double rate_hz, std::size_t quiet_end, double min_snr = 5.0, double max_seconds = 2.0);

// Moves each window's start later, 5 ms at a time, to the first start from
// which one free decay fits the window to within 1.2 times the quiet
// record's noise variance (a window that still holds impacts fits worse),
// while the ring's fitted amplitude stays min_snr times the noise sd (else
// the start that fits best).
void start_after_last_impact(const std::vector<double>& x, FreeDecays& fd, double rate_hz, std::size_t quiet_end,
                             double min_snr = 5.0, double mains_hz = 0.0, int harmonics = 0);

RingDownFit fit_ring_down(const std::vector<double>& x, const std::vector<std::pair<std::size_t, std::size_t>>& windows,
                          double rate_hz, double mains_hz = 0.0, int harmonics = 0);

// The decays of fd whose free ring fits to below max_fit_ratio times the
// noise variance (in the others the bed still moved).
FreeDecays undisturbed(const FreeDecays& fd, double max_fit_ratio);

// fit_ring_down over fd's windows (none found with fewer than two: one decay
// cannot check its own error). Each decay is then fitted alone, and the
// errors are widened, each parameter's by the Birge ratio sqrt(chi^2 / (K - 1))
// of its scatter about the joint fit when it exceeds 1 (a decay the bed still
// disturbed scatters more). An error taken from K decays' scatter is known
// to K - 1 degrees of freedom only, so it is widened again by the Student
// point for them (1.84x from two decays), as the GUM's coverage factor is.
// `found` is judged after.
RingDownFit fit_free_decays(const std::vector<double>& x, const FreeDecays& fd, double rate_hz, double mains_hz, int harmonics);

}  // namespace sensors
