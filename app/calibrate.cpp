#include "calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/yaml_reader.hpp"
#include "sensors/calibration.hpp"
#include "sensors/ring_down.hpp"
#include "sensors/signal.hpp"
#include "sensors/step_analysis.hpp"
#include "sensors/strain_gauge.hpp"

namespace rig_app {

int calibrate(const CalibrateOptions& o) {
  const sensors::LogChannels ch = sensors::read_log_channels(o.log, o.csv);
  sensors::ChannelRoles roles;
  for (int c : o.wall) roles.wall.push_back(c - 1);
  for (int c : o.base) roles.base.push_back(c - 1);
  if (roles.wall.empty() && roles.base.empty()) roles = sensors::roles_from_names(ch.names, o.log);
  for (const auto* cols : {&roles.wall, &roles.base})
    for (int c : *cols)
      if (c < 0 || c >= static_cast<int>(ch.columns.size()))
        throw common::InputError(o.log + ": channel " + std::to_string(c + 1) + " does not exist (the file has " +
                              std::to_string(ch.columns.size()) + ")");
  const double record_s = ch.columns.empty() ? 0.0 : ch.columns[0].size() / ch.rate;

  // The quiet stretch: given, or the unloaded record before the first pour,
  // or (no step mass) the whole log.
  roles.scale = o.scale;
  roles.csv = o.csv;
  sensors::require_values(ch, roles.wall, o.log);
  sensors::require_values(ch, roles.base, o.log);
  std::size_t quiet_end = ch.columns[0].size();
  std::vector<sensors::DetectedStep> steps;
  sensors::LoadRecord rec;
  if (o.step_mass > 0.0) {
    rec = sensors::read_load_record(o.log, roles);
    sensors::StepDetection d;
    d.step_mass_kg = o.step_mass;
    d.expected_window_s = o.step_seconds;
    steps = sensors::analyse_steps(rec, d);
    quiet_end = static_cast<std::size_t>(steps.front().start * ch.rate);
    if (quiet_end == 0) {
      // A pre-record too short to be a plateau: up to 0.1 s before the loaded
      // mass first rises by a tenth of a step (20 ms moving average).
      const std::size_t w = std::max<std::size_t>(1, static_cast<std::size_t>(0.02 * ch.rate));
      double sum = 0.0;
      for (std::size_t i = 0; i < rec.base.size(); ++i) {
        sum += rec.base[i] - rec.wall[i];
        if (i >= w) sum -= rec.base[i - w] - rec.wall[i - w];
        if (i >= w && sum / w > 0.1 * o.step_mass) {
          quiet_end = i > w + static_cast<std::size_t>(0.1 * ch.rate) ? i - w - static_cast<std::size_t>(0.1 * ch.rate) : 0;
          break;
        }
      }
    }
  }
  if (o.step_mass <= 0.0 && o.quiet_seconds <= 0.0) {
    // No step mass and no quiet stretch given: the whole log is taken as quiet,
    // which a log with pours is not. Its loaded mass (base + wall) at the end
    // against the start, in units of the start's noise, tells.
    rec = sensors::read_load_record(o.log, roles);
    const std::size_t n = rec.base.size(), k = std::max<std::size_t>(1, n / 20);
    std::vector<double> load(n);
    for (std::size_t i = 0; i < n; ++i) load[i] = rec.base[i] + rec.wall[i];
    const double m0 = sensors::mean(load, 0, k), s0 = sensors::standard_deviation(load, 0, k), m1 = sensors::mean(load, n - k, n);
    if (std::fabs(m1 - m0) > 10.0 * std::max(s0, 1e-12)) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "%s: the loaded mass changes by %+.4g kg over the log (%.0f times the noise of its first %.1f s): it holds "
                    "pours, which are not noise. Give --step-mass (the pours are found and the stretch before them used) or "
                    "--quiet-seconds S (the first S seconds are unloaded)",
                    o.log.c_str(), m1 - m0, std::fabs(m1 - m0) / std::max(s0, 1e-12), k / ch.rate);
      throw common::InputError(buf);
    }
  }
  if (o.quiet_seconds > 0.0) quiet_end = std::min(quiet_end, static_cast<std::size_t>(o.quiet_seconds * ch.rate));
  if (quiet_end < static_cast<std::size_t>(0.25 * ch.rate))
    throw common::InputError(o.log + ": the quiet stretch before the first pour is " + std::to_string(quiet_end / ch.rate) +
                          " s; at least 0.25 s is needed (give --quiet-seconds, or a log with an unloaded pre-record)");

  std::printf("calibrate: %s, %.1f s at %.0f Hz; noise from the first %.2f s (quiet)\n", o.log.c_str(), record_s, ch.rate,
              quiet_end / ch.rate);
  std::ostringstream yaml;
  yaml << "# rig calibrate " << o.log << ": noise from the first " << quiet_end / ch.rate << " s";
  if (!steps.empty()) yaml << ", ring-down after " << steps.size() << " pour(s)";
  yaml << ".\n# Paste into an experiment file (it replaces its sensors section).\nsensors:\n  sample_rate: " << ch.rate
       << "\n  paths:\n";
  // The shares are the emulator's: its 1/f band and the NI 9237's shaping of white noise.
  sensors::NoiseModelBasis basis;
  basis.pink_low_hz = sensors::NoiseSpec{}.pink_low_hz;
  basis.white_bandwidth_hz = sensors::anti_aliasing(sensors::FilterSpec{}, ch.rate).noise_bandwidth(ch.rate);
  for (const auto& [name, cols] : {std::pair<std::string, std::vector<int>>{"wall", roles.wall}, {"base", roles.base}}) {
    double var = 0.0, white = 0.0, pink = 0.0, hum = 0.0, drift = 0.0, drift_var = 0.0, mains = 0.0;
    int harmonics = 0;
    for (int c : cols) {
      std::vector<double> x(ch.columns[c].begin(), ch.columns[c].begin() + quiet_end);
      // The same units as rig compare reads (the file's, or --scale).
      const double kg = sensors::kg_per_unit(c < static_cast<int>(ch.units.size()) ? ch.units[c] : "", o.scale, o.log,
                                             name, c);
      for (double& v : x) v *= kg;
      const sensors::NoiseEstimate e = sensors::estimate_noise(x, ch.rate, basis);
      std::printf("  %-16s sigma %.3g kg; white %.2f, 1/f %.2f, mains %.2f (%.0f Hz x %d); drift %+.2g +- %.2g kg/s\n",
                  ch.names[c].c_str(), e.sigma, e.white_share, e.pink_share, e.hum_share, e.mains_hz, e.harmonics,
                  e.drift_per_second, e.drift_se);
      var += e.sigma * e.sigma;
      white += e.white_share / cols.size();
      pink += e.pink_share / cols.size();
      hum += e.hum_share / cols.size();
      drift += e.drift_per_second / cols.size();
      drift_var += e.drift_se * e.drift_se / (cols.size() * cols.size());
      mains = std::max(mains, e.mains_hz);
      harmonics = std::max(harmonics, e.harmonics);
    }
    // The path value is the sum of its gauges, whose noise is independent.
    const double resolution = std::sqrt(var);
    // The mount's ring-down: one fit over the free decays after every pour,
    // from where the mass settled, for at most 2 s or half the window.
    sensors::RingDownFit rd;
    if (!steps.empty()) {
      const std::vector<double>& path = name == "wall" ? rec.wall : rec.base;
      std::vector<std::pair<std::size_t, std::size_t>> windows;
      for (const auto& s : steps) {
        const double to = std::min(s.end, s.filled + std::min(2.0, 0.5 * (s.end - s.filled)));
        windows.emplace_back(static_cast<std::size_t>(s.filled * ch.rate), static_cast<std::size_t>(to * ch.rate));
      }
      rd = sensors::fit_ring_down(path, windows, ch.rate, mains, harmonics);
    }
    // A slope within 3 standard errors of zero is the 1/f noise, not a drift:
    // an emulation given it would read a load that is not there.
    const double drift_se = std::sqrt(drift_var);
    const bool drifts = drift * drift > 9.0 * drift_var;
    char drift_note[200];
    std::snprintf(drift_note, sizeof drift_note, "%s drift %+.2g +- %.2g kg/s (1/f noise model over %.1f s): %s", name.c_str(),
                  drift, drift_se, quiet_end / ch.rate, drifts ? "significant, written" : "not significant, written as 0");
    std::printf("  %s\n", drift_note);
    yaml << "    # " << drift_note << "\n";
    const bool found = rd.found;
    std::printf("  %s path: resolution %.3g kg", name.c_str(), resolution);
    char ring_note[240] = "";
    if (found) {
      const auto [lo, hi] = std::minmax_element(rd.amplitudes.begin(), rd.amplitudes.end());
      std::snprintf(ring_note, sizeof ring_note,
                    "mount ring-down %.2f +- %.2f Hz, damping ratio %.4f +- %.4f (one fit over %zu pours; ring %.1f to %.1f "
                    "times the residual sd)",
                    rd.frequency_hz, rd.frequency_se, rd.damping_ratio, rd.damping_se, rd.amplitudes.size(), *lo / rd.noise_sd,
                    *hi / rd.noise_sd);
      std::printf("; %s", ring_note);
    } else if (!steps.empty()) {
      std::printf("; no ring-down stood out of the noise (frequency and damping not determined to 50 %%)");
    }
    std::printf("\n");
    if (found) yaml << "    # " << name << " " << ring_note << "\n";
    yaml << "    - {name: " << name << ", wall: " << (name == "wall" ? "tube" : "base") << ", direction: "
         << (name == "wall" ? "up" : "down") << ", resolution: " << resolution;
    if (found) yaml << ", natural_frequency: " << rd.frequency_hz << ", damping_ratio: " << rd.damping_ratio;
    yaml << ",\n       noise: {white_share: " << white << ", pink_share: " << pink << ", hum_share: " << hum;
    if (mains > 0) yaml << ", mains_hz: " << mains << ", harmonics: " << harmonics;
    else yaml << ", harmonics: 0";
    yaml << ", drift_per_second: " << (drifts ? drift : 0.0) << "}}\n";
  }
  std::ofstream(o.out) << yaml.str();
  std::printf("wrote %s\n", o.out.c_str());
  return 0;
}

}  // namespace rig_app
