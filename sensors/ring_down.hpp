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
};

// One decay per window [begin, end) of x (a pour's end onwards): each window
// is level + slope t + e^{-sigma t} (A cos w t + B sin w t) + the mains lines
// (harmonics of mains_hz; none when 0), with its own level, slope, amplitude,
// phase and hum, and w and sigma shared by all. The frequency starts at each
// of the three strongest peaks above 2 Hz (away from the mains lines) of the
// windows' summed spectra; w and sigma are then found by a pattern search on
// the total squared residual, the linear terms solved exactly at each trial
// (variable projection), and the best of the three kept. The standard errors treat the residual as white,
// which it nearly is near the mount's mode.
RingDownFit fit_ring_down(const std::vector<double>& x, const std::vector<std::pair<std::size_t, std::size_t>>& windows,
                          double rate_hz, double mains_hz = 0.0, int harmonics = 0);

}  // namespace sensors
