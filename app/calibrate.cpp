#include "calibrate.hpp"
#include <memory>
#include "command_inputs.hpp"
#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "common/yaml_reader.hpp"
#include "sensors/calibration.hpp"
#include "sensors/ring_down.hpp"
#include "sensors/signal.hpp"
#include "sensors/step_analysis.hpp"
#include "sensors/strain_gauge.hpp"

namespace rig_app {

namespace {

// What a quiet stretch and a ring can settle: the noise shares need a few
// seconds of low frequencies, a drift against the 1/f noise tens of
// seconds, a ring-down a free decay of several times the noise that lasts
// a few cycles.
constexpr double kShareSeconds = 4.0;
constexpr double kDriftSeconds = 10.0;
constexpr double kRingSnr = 5.0;
constexpr double kRingCycles = 3.0;
constexpr double kFreeDecayFit = 1.5;  // a free decay's residual variance over the quiet noise's, at most

// A path's values, each either determined or refused with its reason.
struct Determined {
  std::vector<std::pair<std::string, double>> values;
  std::vector<std::pair<std::string, std::string>> refused;
  std::vector<std::string> notes;
  void set(const std::string& k, double v) { values.emplace_back(k, v); }
  void refuse(const std::string& k, const std::string& why) { refused.emplace_back(k, why); }
  void note(const std::string& s) { notes.push_back(s); }
  bool has(const std::string& k) const {
    for (const auto& [key, v] : values)
      if (key == k) return true;
    return false;
  }
  double get(const std::string& k) const {
    for (const auto& [key, v] : values)
      if (key == k) return v;
    return 0.0;
  }
  std::string text(const std::string& k) const {
    std::ostringstream s;
    s << get(k);
    return s.str();
  }
};

std::string widening_text(const sensors::RingDownFit& rd) {
  auto one = [&](const char* what, double widening) {
    char s[160];
    if (widening > 1.0)
      std::snprintf(s, sizeof s, "%s error widened %.2fx by the decays' scatter and %.2fx for its %d degree%s of freedom", what,
                    widening, rd.student_factor, rd.scatter_dof, rd.scatter_dof == 1 ? "" : "s");
    else
      std::snprintf(s, sizeof s, "%s within its errors", what);
    return std::string(s);
  };
  return one("frequency", rd.frequency_widening) + "; " + one("damping", rd.damping_widening);
}

}  // namespace

namespace {

sensors::ChannelRoles channel_roles(const CalibrateOptions& o, const sensors::LogChannels& ch) {
  sensors::ChannelRoles roles;
  for (int c : o.wall) roles.wall.push_back(c - 1);
  for (int c : o.base) roles.base.push_back(c - 1);
  if (roles.wall.empty() && roles.base.empty()) roles = sensors::roles_from_names(ch.names, o.log);
  for (const auto* cols : {&roles.wall, &roles.base})
    for (int c : *cols)
      if (c < 0 || c >= static_cast<int>(ch.columns.size()))
        throw common::InputError(o.log + ": channel " + std::to_string(c + 1) + " does not exist (the file has " +
                              std::to_string(ch.columns.size()) + ")");
  roles.scale = o.scale;
  roles.csv = o.csv;
  sensors::require_values(ch, roles.wall, o.log);
  sensors::require_values(ch, roles.base, o.log);
  return roles;
}

// The log's pours (with a step mass) and the quiet stretch before them.
struct QuietStretch {
  std::size_t end = 0;  // samples
  std::vector<sensors::DetectedStep> steps;
  sensors::LoadRecord record;
};

// Up to 0.1 s before the loaded mass first rises by a tenth of a step (20 ms
// moving average): for a pre-record too short to be a plateau.
std::size_t before_first_rise(const sensors::LoadRecord& rec, double rate, double step_mass) {
  const std::size_t w = std::max<std::size_t>(1, static_cast<std::size_t>(0.02 * rate)), lead = static_cast<std::size_t>(0.1 * rate);
  double sum = 0.0;
  for (std::size_t i = 0; i < rec.base.size(); ++i) {
    sum += rec.base[i] - rec.wall[i];
    if (i >= w) sum -= rec.base[i - w] - rec.wall[i - w];
    if (i >= w && sum / w > 0.1 * step_mass) return i > w + lead ? i - w - lead : 0;
  }
  return 0;
}

// No step mass and no quiet stretch given: the whole log is taken as quiet,
// which a log with pours is not. Its loaded mass (base + wall) at the end
// against the start, in units of the start's noise, tells.
void refuse_pours_as_noise(const CalibrateOptions& o, const sensors::LoadRecord& rec, double rate) {
  const std::size_t n = rec.base.size(), k = std::max<std::size_t>(1, n / 20);
  std::vector<double> load(n);
  for (std::size_t i = 0; i < n; ++i) load[i] = rec.base[i] + rec.wall[i];
  const double m0 = sensors::mean(load, 0, k), s0 = sensors::standard_deviation(load, 0, k), m1 = sensors::mean(load, n - k, n);
  if (std::fabs(m1 - m0) <= 10.0 * std::max(s0, 1e-12)) return;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%s: the loaded mass changes by %+.4g kg over the log (%.0f times the noise of its first %.1f s): it holds "
                "pours, which are not noise. Give --step-mass (the pours are found and the stretch before them used) or "
                "--quiet-seconds S (the first S seconds are unloaded)",
                o.log.c_str(), m1 - m0, std::fabs(m1 - m0) / std::max(s0, 1e-12), k / rate);
  throw common::InputError(buf);
}

// The quiet stretch: given, or the unloaded record before the first pour, or
// (no step mass) the whole log.
QuietStretch find_quiet_stretch(const CalibrateOptions& o, const sensors::LogChannels& ch, const sensors::ChannelRoles& roles) {
  QuietStretch q;
  q.end = ch.columns[0].size();
  if (o.step_mass > 0.0) {
    q.record = sensors::read_load_record(o.log, roles);
    sensors::StepDetection d;
    d.step_mass_kg = o.step_mass;
    d.expected_window_s = o.step_seconds;
    q.steps = sensors::analyse_steps(q.record, d);
    // The detected start lags the first grains by up to a few tens of ms (the
    // loaded mass must rise first): the quiet stretch ends 0.1 s before it.
    const double lead = 0.1;
    q.end = q.steps.front().start > 0.25 + lead ? static_cast<std::size_t>((q.steps.front().start - lead) * ch.rate) : 0;
    if (q.end == 0) q.end = before_first_rise(q.record, ch.rate, o.step_mass);
  }
  if (o.step_mass <= 0.0 && o.quiet_seconds <= 0.0) refuse_pours_as_noise(o, sensors::read_load_record(o.log, roles), ch.rate);
  if (o.quiet_seconds > 0.0) q.end = std::min(q.end, static_cast<std::size_t>(o.quiet_seconds * ch.rate));
  if (q.end < static_cast<std::size_t>(0.25 * ch.rate))
    throw common::InputError(o.log + ": the quiet stretch before the first pour is " + std::to_string(q.end / ch.rate) +
                          " s; at least 0.25 s is needed (give --quiet-seconds, or a log with an unloaded pre-record)");
  return q;
}

// A path's gauges' noise over the quiet stretch: each gauge's estimate
// printed, the path's as their sum (independent noise) and mean shares.
struct PathNoise {
  double var = 0.0, white = 0.0, pink = 0.0, hum = 0.0, drift = 0.0, drift_var = 0.0, mains = 0.0;
  int harmonics = 0;
};
PathNoise path_noise(const CalibrateOptions& o, const sensors::LogChannels& ch, const std::string& name, const std::vector<int>& cols,
                     std::size_t quiet_end, const sensors::NoiseModelBasis& basis) {
  PathNoise p;
  for (int c : cols) {
    std::vector<double> x(ch.columns[c].begin(), ch.columns[c].begin() + quiet_end);
    // The same units as rig compare reads (the file's, or --scale).
    const double kg = sensors::kg_per_unit(c < static_cast<int>(ch.units.size()) ? ch.units[c] : "", o.scale, o.log, name, c);
    for (double& v : x) v *= kg;
    const sensors::NoiseEstimate e = sensors::estimate_noise(x, ch.rate, basis);
    std::printf("  %-16s sigma %.3g kg; white %.2f, 1/f %.2f, mains %.2f (%.0f Hz x %d); drift %+.2g +- %.2g kg/s\n",
                ch.names[c].c_str(), e.sigma, e.white_share, e.pink_share, e.hum_share, e.mains_hz, e.harmonics,
                e.drift_per_second, e.drift_se);
    p.var += e.sigma * e.sigma;
    p.white += e.white_share / cols.size();
    p.pink += e.pink_share / cols.size();
    p.hum += e.hum_share / cols.size();
    p.drift += e.drift_per_second / cols.size();
    p.drift_var += e.drift_se * e.drift_se / (cols.size() * cols.size());
    p.mains = std::max(p.mains, e.mains_hz);
    p.harmonics = std::max(p.harmonics, e.harmonics);
  }
  return p;
}

void determine_noise(Determined& values, const PathNoise& p, double quiet_s) {
  char why[400];
  if (quiet_s >= kShareSeconds) {
    values.set("white_share", p.white);
    values.set("pink_share", p.pink);
    values.set("hum_share", p.hum);
    if (p.mains > 0) values.set("mains_hz", p.mains);
    values.set("harmonics", p.mains > 0 ? p.harmonics : 0);
  } else {
    std::snprintf(why, sizeof why, "the quiet stretch is %.2f s; telling 1/f noise and mains from white takes %.0f s", quiet_s,
                  kShareSeconds);
    for (const char* k : {"white_share", "pink_share", "hum_share", "mains_hz"}) values.refuse(k, why);
  }
  // A slope within 3 standard errors of zero is the 1/f noise, not a drift:
  // an emulation given it would read a load that is not there. Over a short
  // stretch the 1/f level itself is unknown, and with it the slope's error.
  const double drift_se = std::sqrt(p.drift_var);
  const bool drifts = p.drift * p.drift > 9.0 * p.drift_var;
  if (quiet_s >= kDriftSeconds) {
    values.set("drift_per_second", drifts ? p.drift : 0.0);
    std::snprintf(why, sizeof why, "drift %+.2g +- %.2g kg/s (1/f noise model over %.1f s): %s", p.drift, drift_se, quiet_s,
                  drifts ? "significant, written" : "not significant, written as 0");
    values.note(why);
  } else {
    std::snprintf(why, sizeof why, "the quiet stretch is %.2f s; a drift against the 1/f noise takes %.0f s", quiet_s, kDriftSeconds);
    values.refuse("drift_per_second", why);
  }
}

// The mount's ring-down: one fit over the free decays after every pour, each
// from the last impact that rang the mount (located in the record).
void determine_ring_down(Determined& values, const std::vector<double>& path, const QuietStretch& q, double rate, const PathNoise& p) {
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  for (const auto& st : q.steps)
    ranges.emplace_back(static_cast<std::size_t>(st.start * rate), static_cast<std::size_t>(st.end * rate));
  sensors::FreeDecays fd = sensors::locate_free_decays(path, ranges, rate, q.end, kRingSnr);
  sensors::start_after_last_impact(path, fd, rate, q.end, kRingSnr, p.mains, p.harmonics);
  const std::size_t located = fd.windows.size();
  double closest = std::numeric_limits<double>::infinity();  // the best fit's residual over the noise
  for (double r : fd.fit_ratio) closest = std::min(closest, r);
  fd = sensors::undisturbed(fd, kFreeDecayFit);
  const sensors::RingDownFit rd = sensors::fit_free_decays(path, fd, rate, p.mains, p.harmonics);
  // Cycles the ring stays above the noise: ln(snr) / (2 pi zeta).
  const double best = fd.snr.empty() ? 0.0 : *std::max_element(fd.snr.begin(), fd.snr.end());
  const double cycles = rd.damping_ratio > 0 ? std::log(best) / (2 * M_PI * rd.damping_ratio) : 0.0;
  char why[400];
  if (located == 0)
    std::snprintf(why, sizeof why, "no pour's last impact rang the mount to %.0f times the noise (the largest ring: %.1f times)",
                  kRingSnr, fd.best_snr);
  else if (fd.windows.empty() && !std::isfinite(closest))
    std::snprintf(why, sizeof why, "after each of the %zu pours' last impact the fitted ring stands less than %.0f times above the noise",
                  located, kRingSnr);
  else if (fd.windows.empty())
    std::snprintf(why, sizeof why,
                  "none of the %zu decays after a pour's last impact fits a free ring to the noise (residual %.2f times the "
                  "noise variance at best): the bed still moved while the ring decayed",
                  located, closest);
  else if (fd.windows.size() < 2)
    std::snprintf(why, sizeof why,
                  "one decay after a pour's last impact fits a free ring to the noise; its error can only be checked "
                  "against another (log more pours)");
  else if (!rd.found)
    std::snprintf(why, sizeof why, "the fit over %zu free decay(s) did not settle the frequency and damping to 50 %% (%s)",
                  fd.windows.size(), widening_text(rd).c_str());
  else if (cycles < kRingCycles)
    std::snprintf(why, sizeof why, "the ring stays above the noise for %.1f cycles, fewer than %.0f", cycles, kRingCycles);
  if (fd.windows.size() < 2 || !rd.found || cycles < kRingCycles) {
    values.refuse("natural_frequency", why);
    values.refuse("damping_ratio", why);
    return;
  }
  values.set("natural_frequency", rd.frequency_hz);
  values.set("damping_ratio", rd.damping_ratio);
  std::snprintf(why, sizeof why,
                "mount ring-down %.3f +- %.2g Hz, damping ratio %.4f +- %.2g (one fit over %zu of %zu free decays, each "
                "from a pour's last impact; ring %.1f to %.1f times the noise; %s)",
                rd.frequency_hz, rd.frequency_se, rd.damping_ratio, rd.damping_se, fd.windows.size(), located,
                *std::min_element(fd.snr.begin(), fd.snr.end()), best, widening_text(rd).c_str());
  values.note(why);
}

// The path's findings on the terminal and as an entry of the fragment's
// `paths:`, each value not determined as a comment with its reason.
void report_path(std::ostringstream& yaml, const std::string& name, const Determined& values) {
  const double resolution = values.get("resolution");
  std::printf("  %s path: resolution %.3g kg\n", name.c_str(), resolution);
  for (const auto& line : values.notes) std::printf("    %s\n", line.c_str());
  for (const auto& [key, reason] : values.refused) std::printf("    %s: not determined (%s)\n", key.c_str(), reason.c_str());
  for (const auto& line : values.notes) yaml << "    # " << name << " " << line << "\n";
  for (const auto& [key, reason] : values.refused) yaml << "    # " << name << " " << key << ": not determined (" << reason << ")\n";
  yaml << "    - {name: " << name << ", wall: " << (name == "wall" ? "tube" : "base") << ", direction: "
       << (name == "wall" ? "up" : "down") << ", resolution: " << resolution;
  for (const char* k : {"natural_frequency", "damping_ratio"})
    if (values.has(k)) yaml << ", " << k << ": " << values.get(k);
  std::string noise;
  for (const char* k : {"white_share", "pink_share", "hum_share", "mains_hz", "harmonics", "drift_per_second"})
    if (values.has(k)) noise += std::string(noise.empty() ? "" : ", ") + k + ": " + values.text(k);
  if (!noise.empty()) yaml << ",\n       noise: {" << noise << "}";
  yaml << "}\n";
}

}  // namespace

int calibrate(const CalibrateOptions& o) {
  const sensors::LogChannels ch = sensors::read_log_channels(o.log, o.csv);
  const sensors::ChannelRoles roles = channel_roles(o, ch);
  const double record_s = ch.columns.empty() ? 0.0 : ch.columns[0].size() / ch.rate;
  const QuietStretch q = find_quiet_stretch(o, ch, roles);
  const double quiet_s = q.end / ch.rate;
  std::printf("calibrate: %s, %.1f s at %.0f Hz; noise from the first %.2f s (quiet)\n", o.log.c_str(), record_s, ch.rate, quiet_s);
  std::ostringstream yaml;
  yaml << "# rig calibrate " << o.log << ": noise from the first " << quiet_s << " s";
  if (!q.steps.empty()) yaml << ", ring-down after " << q.steps.size() << " pour(s)";
  yaml << ".\n# Paste into an experiment file (it replaces its sensors section).\nsensors:\n  sample_rate: " << ch.rate
       << "\n  paths:\n";
  // The shares are the emulator's: its 1/f band and the NI 9237's shaping of white noise.
  sensors::NoiseModelBasis basis;
  basis.pink_low_hz = sensors::NoiseSpec{}.pink_low_hz;
  basis.white_bandwidth_hz = sensors::anti_aliasing(sensors::FilterSpec{}, ch.rate).noise_bandwidth(ch.rate);
  std::vector<std::string> missing;  // required fields not determined, as path.field
  for (const auto& [name, cols] : {std::pair<std::string, std::vector<int>>{"wall", roles.wall}, {"base", roles.base}}) {
    const PathNoise noise = path_noise(o, ch, name, cols, q.end, basis);
    Determined values;
    values.set("resolution", std::sqrt(noise.var));
    determine_noise(values, noise, quiet_s);
    if (!q.steps.empty()) determine_ring_down(values, name == "wall" ? q.record.wall : q.record.base, q, ch.rate, noise);
    report_path(yaml, name, values);
    for (const auto& r : o.require)
      if (!values.has(r)) missing.push_back(name + "." + r);
  }
  std::ofstream(o.out) << yaml.str();
  std::printf("wrote %s\n", o.out.c_str());
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    std::fprintf(stderr, "rig calibrate: required but not determined: %s (see the reasons above)\n", list.c_str());
    return 3;
  }
  return 0;
}

Command add_calibrate_command(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  auto* cmd = app.add_subcommand("calibrate", "estimate the gauges' noise and the mounts' ring-down from a lab log, as a sensors: section");
  cmd->add_option("log", o->log, "a lab log: LabVIEW .lvm or catman .csv")->required();
  cmd->add_option("--out,-o", o->out, "the YAML fragment to write")->capture_default_str();
  add_channel_options(cmd, o->wall, o->base, o->scale, o->csv);
  cmd->add_option("--step-mass", o->step_mass, "kg per pour: find the pours (noise before the first, ring-down after each)")
      ->check(kPositive);
  cmd->add_option("--step-seconds", o->step_seconds, "length of a filling step, pour and wait (s)")
      ->check(kPositive)->capture_default_str();
  cmd->add_option("--quiet-seconds", o->quiet_seconds, "take the noise from the first SECONDS only")->check(kPositive);
  const std::vector<std::string> fields = {"resolution", "white_share", "pink_share", "hum_share", "mains_hz",
                                           "drift_per_second", "natural_frequency", "damping_ratio"};
  cmd->add_option("--require", o->require,
                  "fields that must be determined on both paths, else exit 3 (resolution, white_share, pink_share, "
                  "hum_share, mains_hz, drift_per_second, natural_frequency, damping_ratio)")
      ->delimiter(',')
      ->check(CLI::IsMember(fields));
  return {cmd, [o] {
            if (o->wall.empty() != o->base.empty()) throw common::InputError("rig calibrate: give both --wall and --base, or neither");
            return calibrate(*o);
          }};
}

}  // namespace rig_app
