#include "plan.hpp"
#include <memory>
#include "command_inputs.hpp"
#include "commands.hpp"

#include <algorithm>
#include <cstdarg>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/statistics.hpp"
#include "common/units.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"
#include "rig/step_noise.hpp"
#include "run_experiment.hpp"
#include "sensors/strain_gauge.hpp"

namespace rig_app {

namespace {

using Runs = std::vector<std::vector<protocols::StepResult>>;

// plan.md and the terminal get the same text.
class Report {
 public:
  [[gnu::format(printf, 2, 3)]] void say(const char* fmt, ...) {
    char buf[1024];
    va_list args;
    va_start(args, fmt);
    std::vsnprintf(buf, sizeof buf, fmt, args);
    va_end(args);
    std::fputs(buf, stdout);
    md_ << buf;
  }
  std::string text() const { return md_.str(); }

 private:
  std::ostringstream md_;
};

// The largest mean wall force of the emulated steps, with its scatter and noise.
struct Peak {
  double value = -1e300, h_over_d = 0.0, sd = 0.0, noise = 0.0;
  int step = 0;
};

// A short emulation: the expected signal of the first steps and the scatter
// between realizations.
Runs emulate(const protocols::Experiment& e, const PlanOptions& o, Report& rep) {
  const auto t0 = std::chrono::steady_clock::now();
  Runs runs;
  for (int r = 0; r < e.realizations; ++r) {
    std::fprintf(stderr, "  emulating realization %d/%d (%d steps, shortcuts on) ...\n", r + 1, e.realizations, e.protocol.steps);
    runs.push_back(protocols::run_realization(e, r, o.threads).steps);
  }
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& r : runs)
    for (const auto& st : r)
      if (const std::string note = e.short_pour_note(st.grains); !note.empty()) {
        rep.say("**Warning:** emulated realization %d, step %d: %s.\n\n", st.realization + 1, st.step, note.c_str());
        std::fprintf(stderr, "rig plan: warning: realization %d step %d: %s\n", st.realization + 1, st.step, note.c_str());
      }
  rep.say("Emulated: %d step(s) x %d realization(s), all shortcuts on, %.0f s of run time.\n\n", e.protocol.steps,
          e.realizations, run_s);
  return runs;
}

// The table of the expected signal per step (also plan.csv); returns the peak.
Peak signal_table(const Runs& runs, int steps, double step_mass, double noise_wall, const std::string& csv_path,
                  Report& rep) {
  rep.say("## Expected signal per step\n\n| step | h/d | wall force / M g (mean of emulated realizations) | sd between "
          "realizations | sensor noise on the step value / M g |\n|---:|---:|---:|---:|---:|\n");
  std::ofstream csv(csv_path);
  csv << "step,h_over_d,wall_norm_mean,wall_norm_sd_realizations,sensor_noise_norm\n";
  Peak peak;
  for (int k = 0; k < steps; ++k) {
    std::vector<double> w, hd;
    for (const auto& r : runs)
      if (k < static_cast<int>(r.size())) {
        w.push_back(r[k].dem_wall_force_kg / r[k].loaded_mass_kg);
        hd.push_back(r[k].h_over_d);
      }
    if (w.empty()) continue;
    const double n = static_cast<double>(w.size());
    double m = 0.0, h = 0.0, m2 = 0.0;
    for (std::size_t q = 0; q < w.size(); ++q) { m += w[q]; h += hd[q]; }
    m /= n;
    h /= n;
    for (double v : w) m2 += std::pow(v - m, 2);
    const double sd = w.size() > 1 ? std::sqrt(m2 / (n - 1)) : 0.0;
    const double noise = noise_wall / ((k + 1) * step_mass);
    rep.say("| %d | %.1f | %+.4f | %.4f | %.5f |\n", k + 1, h, m, sd, noise);
    csv << k + 1 << "," << h << "," << m << "," << sd << "," << noise << "\n";
    if (m > peak.value) peak = {m, h, sd, noise, k + 1};
  }
  return peak;
}

// n = ((z_conf + z_power) sigma / effect)^2 for a one-sample test of the
// effect (or a two-sample test of a difference).
void realizations_needed(const Peak& peak, int emulated, const PlanOptions& o, Report& rep) {
  const double z = common::normal_quantile(0.5 + 0.5 * o.confidence) + common::normal_quantile(o.power);
  const double sigma = std::sqrt(peak.sd * peak.sd + peak.noise * peak.noise);
  rep.say("## Realizations needed\n\n");
  if (o.difference > 0.0) {
    const double n = 2.0 * std::pow(z * sigma / o.difference, 2);
    rep.say("To tell two configurations apart by %.4g of M g (per-realization sd %.4g: scatter %.4g, noise %.4g) at %.0f%% "
            "confidence with %.0f%% power: %d realizations of each.\n\n",
            o.difference, sigma, peak.sd, peak.noise, 100 * o.confidence, 100 * o.power,
            std::max(2, static_cast<int>(std::ceil(n))));
  } else if (peak.value > 0.0 && sigma > 0.0) {
    const double n = std::pow(z * sigma / peak.value, 2);
    rep.say("To show the largest emulated upward wall force, %+.4f of M g at h/d %.1f, is above zero (per-realization sd "
            "%.4g: scatter %.4g, noise %.4g) at %.0f%% confidence with %.0f%% power: %d realization(s). The scatter "
            "comes from only %d emulated realizations; emulate more for a firmer number.\n\n",
            peak.value, peak.h_over_d, sigma, peak.sd, peak.noise, 100 * o.confidence, 100 * o.power,
            std::max(2, static_cast<int>(std::ceil(n))), emulated);
  } else {
    rep.say("The emulated steps show no upward wall force to resolve (largest %+.4f of M g); emulate more "
            "steps (--emulate-steps) to reach the reverse Janssen peak.\n\n", peak.value);
  }
}

// Is the window long enough: the mounts' ring-down, the bed's settling, and
// whether its length matters (with 1/f noise the mean's scatter against the
// tare hardly falls with a longer window).
void window_section(const protocols::Experiment& full, const Runs& runs, const rig::PathSensors* wall,
                    const rig::PathSensors* base, double noise_wall, Report& rep) {
  const int steps = full.step_count();
  const double step_time = full.pour_duration() + full.protocol.waiting_time, m_s = full.step_mass();
  const double before = full.protocol.waiting_time - full.protocol.averaging_window;  // s from the pour's end to the window
  rep.say("## Window and averaging\n\n");
  double quiet = 0.0;
  for (const auto& r : runs)
    for (const auto& s : r) quiet = std::max(quiet, s.quiet_at_s >= 0 ? s.quiet_at_s - full.pour_duration() : step_time);
  for (const rig::PathSensors* ps : {wall, base}) {
    if (!ps) continue;
    const double tau = 1.0 / (ps->path.mount.damping_ratio * 2 * M_PI * ps->path.mount.natural_frequency);
    // A ring of one step's mass decays below a tenth of the resolution after this long.
    const double needed = tau * std::log(std::max(1.0, m_s / (0.1 * ps->resolution_kg)));
    rep.say("- %s mount: %.0f Hz, damping %.3f, decay time %.3g s. A ring of one step's mass (%.3g kg) falls below a tenth "
            "of the resolution (%.2g kg) %.3g s after the pour; the averaging starts %.4g s after it: %s.\n",
            ps->path.name.c_str(), ps->path.mount.natural_frequency, ps->path.mount.damping_ratio, tau, m_s,
            0.1 * ps->resolution_kg, needed, before, needed < before ? "long enough" : "NOT long enough");
  }
  rep.say("- The emulated bed came to rest (every grain below 5 mm/s, forces steady) at most %.2f s after a "
          "pour ended: %s.\n\n", quiet, quiet < before ? "before the averaging starts" : "NOT before the averaging starts");
  if (!wall || !(noise_wall > 0.0)) return;
  const double half = rig::step_noise_sd(full.sensors, *wall, steps, step_time, 0.5 * full.protocol.averaging_window, 4);
  const double ratio = half / noise_wall;  // white noise alone: sqrt(2) = 1.41
  rep.say("- Window length: the wall's step noise is %.3g kg over the %.4g s window and %.3g kg over half of it (%.2fx; "
          "white noise alone would give 1.41x): %s\n\n",
          noise_wall, full.protocol.averaging_window, half, ratio,
          ratio < 1.2 ? "the window length hardly matters, the 1/f noise against the tare dominates; a shorter wait "
                        "would cost little precision."
                      : "a longer window still lowers the noise.");
}

// The largest load on a gauge against its ADC range, and the files' size.
void ranges_and_files(const protocols::Experiment& full, const rig::PathSensors* wall, const rig::PathSensors* base,
                      Report& rep) {
  rep.say("## Channel ranges\n\n");
  const int steps = full.step_count();
  const double total_mass = steps * full.step_mass();
  for (const rig::PathSensors* ps : {wall, base}) {
    if (!ps) continue;
    // A gauge carries half its path; the base carries the whole fill, the wall
    // at most a fraction of it (take half, beyond the paper's largest).
    const double load_kg = 0.5 * (ps->path.role() == rig::PathRole::Base ? 1.1 * total_mass : 0.5 * total_mass);
    const double volts = load_kg * common::kGravity * ps->bridge.volts_per_newton();
    rep.say("- %s gauges: up to %.3g kg each, %.3g mV at the ADC against a range of +-%.3g mV: %s.\n",
            ps->path.name.c_str(), load_kg, volts * 1e3, ps->adc.range * 1e3,
            volts < ps->adc.range ? "no clipping" : "CLIPS: lower the gain or the bridge excitation");
  }
  const double step_time = full.pour_duration() + full.protocol.waiting_time;
  const double record_s = full.sensors.pre_record + steps * step_time, bytes = estimated_output_bytes(full);
  rep.say("\n## Files\n\nThe acquisition files of %d realization(s) take about %.0f MB (LVM, catman CSV, "
          "truth CSV and run.h5; %.2f MB per recorded second and realization over %.0f s).\n",
          full.realizations, bytes / 1e6, bytes / 1e6 / (full.realizations * record_s), record_s);
}

}  // namespace

int plan(const protocols::Experiment& full, const PlanOptions& o) {
  namespace fs = std::filesystem;
  fs::create_directories(o.out_dir);
  const int steps = full.step_count();
  const double step_time = full.pour_duration() + full.protocol.waiting_time;
  const double m_s = full.step_mass();
  Report rep;
  rep.say("# Plan: %s\n\n%d steps of %.4g kg (%d beads of %.3g mm) into D = %.0f mm, %.4g s pour + %.4g s wait, "
          "mean of the last %.4g s; %d realization(s) planned.\n\n",
          full.name.c_str(), steps, m_s, static_cast<int>(std::llround(m_s / full.particle_mass())),
          full.particle_diameter * 1e3, full.tube.tube_diameter * 1e3, full.pour_duration(), full.protocol.waiting_time,
          full.protocol.averaging_window, full.realizations);
  protocols::Experiment e = full;
  e.protocol.steps = std::min(o.emulate_steps, steps);
  e.protocol.loaded_mass.reset();
  e.realizations = o.emulate_realizations;
  const Runs runs = emulate(e, o, rep);
  // Sensor noise on a step value.
  const rig::PathSensors* wall = nullptr;
  const rig::PathSensors* base = nullptr;
  for (const auto& ps : full.sensors.paths) {
    if (ps.path.role() == rig::PathRole::Tube && !wall) wall = &ps;
    if (ps.path.role() == rig::PathRole::Base && !base) base = &ps;
  }
  auto noise_of = [&](const rig::PathSensors* ps) {
    return ps ? rig::step_noise_sd(full.sensors, *ps, steps, step_time, full.protocol.averaging_window, 4) : 0.0;
  };
  const double noise_wall = noise_of(wall), noise_base = noise_of(base);
  const Peak peak = signal_table(runs, e.protocol.steps, m_s, noise_wall, (fs::path(o.out_dir) / "plan.csv").string(), rep);
  rep.say("\nSensor noise on one step's mean (the %.4g s window, white + 1/f + mains, from noise-only records through the "
          "gauge chain): wall %.3g kg, base %.3g kg.\n\n",
          full.protocol.averaging_window, noise_wall, noise_base);
  // The effect is taken from the emulated steps; if they stop before the
  // planned ones, the peak may lie later and be larger (certainly so when the
  // wall force still rises at the last), and the counts below too high.
  if (e.protocol.steps < steps) {
    rep.say("**Warning:** the effect size comes from the first %d of %d steps (h/d up to %.1f)%s: the reverse Janssen peak "
            "may lie later and be larger, so the realization counts below may be too high. Emulate more steps "
            "(--emulate-steps %d) for the counts at the peak.\n\n",
            e.protocol.steps, steps, peak.h_over_d,
            peak.step == e.protocol.steps ? ", and the wall force still rises at the last of them" : "", steps);
    std::fprintf(stderr, "rig plan: warning: the effect size comes from the first %d of %d steps; see plan.md\n",
                 e.protocol.steps, steps);
  }
  realizations_needed(peak, e.realizations, o, rep);
  window_section(full, runs, wall, base, noise_wall, rep);
  ranges_and_files(full, wall, base, rep);
  std::ofstream(fs::path(o.out_dir) / "plan.md") << rep.text();
  std::printf("\nwrote %s/plan.md and plan.csv\n", o.out_dir.c_str());
  return 0;
}

namespace {
struct PlanCommand {
  PlanOptions plan;
  std::string file;
  std::vector<std::string> overrides;
};

int plan_command(const PlanCommand& c) {
  if (c.plan.campaign.empty()) {
    const auto e = load_experiment(c.file, c.overrides);
    protocols::experiment_timestep(e);
    return plan(e, c.plan);
  }
  // The sensors from the file given, else the campaign's own base experiment, else the default.
  namespace fs = std::filesystem;
  const fs::path dir = fs::is_directory(c.plan.campaign) ? fs::path(c.plan.campaign) : fs::path(c.plan.campaign).parent_path();
  const std::string base = (dir / "base_experiment.yaml").string();
  const auto e = load_experiment(c.file.empty() && fs::exists(base) ? base : c.file, c.overrides);
  return plan_campaign(c.plan.campaign, e, c.plan);
}
}  // namespace

Command add_plan_command(CLI::App& app) {
  auto c = std::make_shared<PlanCommand>();
  PlanOptions& pl = c->plan;
  auto* cmd = app.add_subcommand("plan", "before building an experiment: expected signal, noise, realizations needed, window, "
                                         "clipping and file sizes, from the sensor model and a short emulation");
  cmd->add_option("file", c->file, "experiment YAML file (no file: the embedded default)");
  add_set_option(cmd, c->overrides);
  cmd->add_option("--out,-o", pl.out_dir, "where plan.md and plan.csv go")->capture_default_str();
  cmd->add_option("--emulate-steps", pl.emulate_steps, "filling steps to emulate")->check(kPositive)->capture_default_str();
  cmd->add_option("--emulate-realizations", pl.emulate_realizations, "realizations to emulate (their spread is the scatter)")
      ->check(CLI::Range(2, 100))->capture_default_str();
  cmd->add_option("--confidence", pl.confidence, "two-sided confidence level")->check(CLI::Range(0.5, 0.9999))->capture_default_str();
  cmd->add_option("--power", pl.power, "probability of resolving the effect")->check(CLI::Range(0.5, 0.9999))->capture_default_str();
  cmd->add_option("--difference", pl.difference, "resolve this difference of wall force / M g between two configurations")
      ->check(kPositive);
  cmd->add_option("--threads,-j", pl.threads, "threads of the emulation")->check(kPositive);
  cmd->add_option("--campaign", pl.campaign,
                  "plan from a finished campaign instead of an emulation: a rig sweep --out directory, its summary.csv or "
                  "campaign.h5 (seed scatter per step, realizations needed; the sensors from FILE, else the campaign's "
                  "base_experiment.yaml, else the default)");
  return {cmd, [c] { return plan_command(*c); }};
}

}  // namespace rig_app
