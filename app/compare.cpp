#include "compare.hpp"
#include <memory>
#include "command_inputs.hpp"
#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "common/yaml_reader.hpp"
#include "lab_formats/lvm.hpp"
#include "protocols/experiment.hpp"
#include "rig/step_noise.hpp"
#include "sensors/step_analysis.hpp"

namespace rig_app {

namespace {

namespace fs = std::filesystem;

struct Side {
  std::string name;
  std::vector<std::vector<sensors::DetectedStep>> runs;  // per realization
  std::vector<sensors::LoadRecord> records;
};

struct Stat {
  double mean = 0.0, sd = 0.0, se = 0.0;
  int n = 0;
};

// Mean, sd and standard error over realizations of a step's value. With one
// realization there is no spread to take: the standard error is the sensor
// noise on a step's value (`step_noise_kg`, from the sensor model), which
// leaves out the flow's own scatter from realization to realization.
Stat over_runs(const Side& s, std::size_t k, bool wall, double step_noise_kg) {
  Stat st;
  std::vector<double> v;
  double norm = 0.0;
  for (const auto& r : s.runs) {
    if (k >= r.size()) continue;
    norm = r[k].loaded_mass > 0 ? 1.0 / r[k].loaded_mass : 0.0;
    v.push_back((wall ? r[k].wall_mean : r[k].base_mean) * norm);
  }
  st.n = static_cast<int>(v.size());
  if (v.empty()) return st;
  for (double x : v) st.mean += x;
  st.mean /= v.size();
  for (double x : v) st.sd += (x - st.mean) * (x - st.mean);
  st.sd = v.size() > 1 ? std::sqrt(st.sd / (v.size() - 1)) : 0.0;
  st.se = v.size() > 1 ? st.sd / std::sqrt(static_cast<double>(v.size())) : step_noise_kg * norm;
  return st;
}

// A steps.csv column per realization and step: [realization - 1][step - 1].
std::vector<std::vector<double>> steps_table(const std::string& csv, const std::string& column) {
  std::ifstream f(csv);
  if (!f) throw common::InputError(csv + ": cannot read (is the simulation directory a `rig run` result?)");
  std::string header, line;
  std::getline(f, header);
  const auto names = formats::split_csv_fields(header, ',');
  const auto it = std::find(names.begin(), names.end(), column);
  if (it == names.end()) throw common::InputError(csv + ": no column " + column);
  const std::size_t col = static_cast<std::size_t>(it - names.begin());
  std::vector<std::vector<double>> out;
  while (std::getline(f, line)) {
    const auto cells = formats::split_csv_fields(line, ',');
    if (cells.size() <= col) continue;
    const int r = std::stoi(cells[0]), k = std::stoi(cells[1]);
    if (r < 1 || k < 1) continue;
    if (out.size() < static_cast<std::size_t>(r)) out.resize(static_cast<std::size_t>(r));
    auto& row = out[static_cast<std::size_t>(r - 1)];
    if (row.size() < static_cast<std::size_t>(k)) row.resize(static_cast<std::size_t>(k), std::nan(""));
    row[static_cast<std::size_t>(k - 1)] = std::stod(cells[col]);
  }
  return out;
}

// Refuses (exit 2) a side whose steps do not follow the protocol compared
// against: each step's loaded mass (base minus wall) must rise by the step
// mass, and each window but the last must last the protocol's pour and wait,
// within a fifth of a step mass plus 3 sensor noise sd, and a tenth of the
// window. Found otherwise, the two are different experiments (or the steps
// were found wrong), and a table of differences would mislead.
void check_protocol(const Side& s, const sensors::StepDetection& d, double noise_kg, const std::string& source,
                    const std::string& remedy) {
  for (std::size_t r = 0; r < s.runs.size(); ++r) {
    const auto& steps = s.runs[r];
    std::ostringstream found;
    bool wrong = false;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const double rise = steps[k].measured_mass - (k > 0 ? steps[k - 1].measured_mass : 0.0);
      const double length = steps[k].end - steps[k].start;
      found << (k ? ", " : "") << std::setprecision(3) << rise << " kg in " << length << " s";
      wrong |= std::fabs(rise - d.step_mass_kg) > 0.2 * d.step_mass_kg + 3.0 * noise_kg;
      wrong |= d.starts.empty() && k + 1 < steps.size() && d.expected_window_s > 0.0 &&
               std::fabs(length - d.expected_window_s) > 0.1 * d.expected_window_s;
    }
    if (!wrong) continue;
    std::ostringstream m;
    m << (s.records.size() > r ? s.records[r].source : source) << ": " << steps.size() << " step(s) found, loading "
      << found.str() << "; the protocol compared against pours " << d.step_mass_kg << " kg per step every "
      << d.expected_window_s << " s. These are different experiments, or the steps were found wrong: " << remedy;
    throw common::InputError(m.str());
  }
}

// A trace of the path forces (kg), decimated to `rate` Hz, for the figures.
void write_trace(const std::string& path, const sensors::LoadRecord& r, double rate) {
  std::ofstream f(path);
  f << "time_s,wall_kg,base_kg\n";
  const std::size_t every = std::max<std::size_t>(1, static_cast<std::size_t>(r.rate / rate));
  for (std::size_t i = 0; i + every <= r.wall.size(); i += every) {
    double w = 0, b = 0;
    for (std::size_t q = 0; q < every; ++q) { w += r.wall[i + q]; b += r.base[i + q]; }
    f << (i + 0.5 * every) / r.rate << "," << w / every << "," << b / every << "\n";
  }
}

// Both sides through the same code: records, then steps. The simulation's
// forces are over the mass it loaded (its steps.csv), as its own steps.csv
// gives them; the lab's over the step mass times the step.
void read_sides(const CompareOptions& o, const protocols::Experiment& e, const sensors::StepDetection& d, Side& lab, Side& sim) {
  sensors::ChannelRoles roles;
  for (int c : o.wall) roles.wall.push_back(c - 1);
  for (int c : o.base) roles.base.push_back(c - 1);
  roles.scale = o.scale;
  roles.tare_seconds = o.tare_seconds;
  roles.csv = o.csv;
  for (const std::string& log : o.logs) {
    lab.records.push_back(sensors::read_load_record(log, roles));
    sensors::StepDetection dl = d;
    dl.starts = o.starts;
    lab.runs.push_back(sensors::analyse_steps(lab.records.back(), dl));
  }
  for (int k = 1;; ++k) {
    const std::string f = o.sim_dir + "/realization_" + std::to_string(k) + "/acquisition.lvm";
    if (!fs::exists(f)) break;
    sim.records.push_back(sensors::read_load_record(f, {}));
    // Pour times given for the lab: the simulation's are its own protocol's.
    sensors::StepDetection ds = d;
    if (!o.starts.empty())
      for (int k = 0; k < e.step_count(); ++k) ds.starts.push_back(e.sensors.pre_record + k * d.expected_window_s);
    sim.runs.push_back(sensors::analyse_steps(sim.records.back(), ds));
  }
  if (sim.runs.empty()) throw common::InputError("--sim " + o.sim_dir + ": no realization_<k>/acquisition.lvm");
  const auto loaded = steps_table(o.sim_dir + "/steps.csv", "loaded_mass_kg");
  for (std::size_t r = 0; r < sim.runs.size() && r < loaded.size(); ++r)
    for (std::size_t k = 0; k < sim.runs[r].size() && k < loaded[r].size(); ++k)
      if (loaded[r][k] > 0.0) sim.runs[r][k].loaded_mass = loaded[r][k];
}

// What the table's rows add up to.
struct Overall {
  double sum2 = 0.0, lab_peak = -1e300, sim_peak = -1e300, lab_peak_hd = 0, sim_peak_hd = 0;
  int compared = 0, same_sign = 0;
};

// The step table, on the terminal (with its legend) and into compare.csv.
Overall compare_steps(const Side& lab, const Side& sim, const std::vector<double>& hd, std::size_t steps, const double noise_kg[2],
                      const std::string& se_basis, std::ofstream& csv) {
  std::printf("%4s %6s %22s %22s %10s %8s %9s %9s\n", "step", "h/d", "lab wall/Mg", "sim wall/Mg", "diff", "diff/se",
              "lab base", "sim base");
  // A +- sd, or "(n = 1)" when there is one realization and no spread to give.
  auto spread = [](const Stat& st) {
    char b[32];
    if (st.n > 1) std::snprintf(b, sizeof b, "+- %-8.4f", st.sd);
    else std::snprintf(b, sizeof b, "%-11s", st.n == 1 ? "(n = 1)" : "");
    return std::string(b);
  };
  Overall all;
  std::vector<std::string> legend;  // what each * marks
  bool any_extrapolated = false;
  for (std::size_t k = 0; k < steps; ++k) {
    const Stat lw = over_runs(lab, k, true, noise_kg[0]), sw = over_runs(sim, k, true, noise_kg[0]);
    const Stat lb = over_runs(lab, k, false, noise_kg[1]), sb = over_runs(sim, k, false, noise_kg[1]);
    // Steps the simulation lacks: h/d extrapolated from its last two steps (marked ~).
    double h = k < hd.size() ? hd[k] : std::nan("");
    const bool extrapolated = k >= hd.size() && hd.size() >= 2;
    if (extrapolated) h = hd.back() + static_cast<double>(k + 1 - hd.size()) * (hd.back() - hd[hd.size() - 2]);
    std::string notes;
    for (const auto* s : {&lab, &sim})
      for (std::size_t r = 0; r < s->runs.size(); ++r)
        if (k < s->runs[r].size() && !s->runs[r][k].note.empty())
          notes += s->name + " " + std::to_string(r + 1) + ": " + s->runs[r][k].note;
    const bool both = lw.n > 0 && sw.n > 0;
    const double diff = both ? sw.mean - lw.mean : std::nan("");
    const double se = std::sqrt(lw.se * lw.se + sw.se * sw.se);
    const double z = both && se > 0 ? diff / se : std::nan("");
    if (both) {
      all.sum2 += diff * diff;
      ++all.compared;
      all.same_sign += (lw.mean >= 0) == (sw.mean >= 0);
    }
    if (lw.n && lw.mean > all.lab_peak) { all.lab_peak = lw.mean; all.lab_peak_hd = h; }
    if (sw.n && sw.mean > all.sim_peak) { all.sim_peak = sw.mean; all.sim_peak_hd = h; }
    char row[512];
    std::snprintf(row, sizeof row, "%zu,%.6g,%d,%.6g,%.6g,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,", k + 1, h, lw.n, lw.mean, lw.sd,
                  sw.n, sw.mean, sw.sd, diff, z, lw.se, sw.se, lb.mean, sb.mean);
    csv << row << '"' << se_basis << "\",\"" << notes << (extrapolated ? std::string(notes.empty() ? "" : "; ") + "h/d extrapolated" : "") << "\"\n";
    char hs[16];
    std::snprintf(hs, sizeof hs, "%s%.1f", extrapolated ? "~" : "", h);
    std::printf("%4zu %6s %+10.4f %s %+10.4f %s %+10.4f %8.2f %+9.4f %+9.4f%s\n", k + 1, hs, lw.mean, spread(lw).c_str(), sw.mean,
                spread(sw).c_str(), diff, z, lb.mean, sb.mean, notes.empty() ? "" : "  *");
    if (!notes.empty()) legend.push_back("  * step " + std::to_string(k + 1) + ": " + notes);
    any_extrapolated |= extrapolated;
  }
  if (any_extrapolated)
    std::printf("  ~ h/d extrapolated from the simulation's last two steps (the log has more steps than the simulation)\n");
  for (const auto& line : legend) std::printf("%s\n", line.c_str());
  return all;
}

void write_metrics(const Overall& all, const std::string& out_dir) {
  if (all.compared == 0) return;
  const double rms = std::sqrt(all.sum2 / all.compared);
  std::printf("overall: RMS difference %.4f over %d steps; peak wall/Mg lab %+.4f at h/d %.1f, simulation %+.4f at h/d %.1f; "
              "sign agrees in %d of %d steps\n",
              rms, all.compared, all.lab_peak, all.lab_peak_hd, all.sim_peak, all.sim_peak_hd, all.same_sign, all.compared);
  std::ofstream m(out_dir + "/metrics.csv");
  m << "steps_compared,rms_difference,lab_peak,lab_peak_h_over_d,sim_peak,sim_peak_h_over_d,sign_agreement\n"
    << all.compared << "," << rms << "," << all.lab_peak << "," << all.lab_peak_hd << "," << all.sim_peak << "," << all.sim_peak_hd
    << "," << static_cast<double>(all.same_sign) / all.compared << "\n";
}

}  // namespace

int compare(const CompareOptions& o) {
  if (o.logs.empty()) throw common::InputError("rig compare: give at least one lab log (LVM or catman CSV)");
  if (!fs::is_directory(o.sim_dir)) throw common::InputError("--sim " + o.sim_dir + ": not a directory");
  const std::string exp_file = o.sim_dir + "/experiment.yaml";
  if (!fs::is_regular_file(exp_file)) throw common::InputError("--sim " + o.sim_dir + ": no experiment.yaml (not a `rig run` result)");
  const protocols::Experiment e = protocols::load_experiment_file(exp_file);

  sensors::StepDetection d;
  d.step_mass_kg = o.step_mass > 0 ? o.step_mass : e.step_mass();
  d.averaging_s = o.averaging > 0 ? o.averaging : e.protocol.averaging_window;
  d.expected_window_s = e.pour_duration() + e.protocol.waiting_time;
  Side lab{"lab", {}, {}}, sim{"simulation", {}, {}};
  read_sides(o, e, d, lab, sim);
  const auto hd_table = steps_table(o.sim_dir + "/steps.csv", "h_over_d");
  const std::vector<double> hd = hd_table.empty() ? std::vector<double>{} : hd_table[0];  // realization 1's (the others' are alike)

  std::size_t steps = 0;
  for (const auto* s : {&lab, &sim})
    for (const auto& r : s->runs) steps = std::max(steps, r.size());
  // The sensor noise on one step's value, for a side with one realization:
  // the experiment's sensor model (the lab's sensors, if it was calibrated).
  double noise_kg[2] = {0.0, 0.0};  // wall, base
  for (const auto& ps : e.sensors.paths)
    for (int q = 0; q < 2; ++q)
      if (ps.path.role() == (q == 0 ? rig::PathRole::Tube : rig::PathRole::Base))
        noise_kg[q] = rig::step_noise_sd(e.sensors, ps, static_cast<int>(steps), d.expected_window_s, d.averaging_s, 4);
  const double mass_noise = std::hypot(noise_kg[0], noise_kg[1]);
  char given[160];
  std::snprintf(given, sizeof given, "%.4g kg per step", e.step_mass());
  check_protocol(sim, d, mass_noise, o.sim_dir,
                 o.step_mass > 0 ? "the simulation pours " + std::string(given) +
                                       "; compare a log poured like it (drop --step-mass), or run a simulation of the log's protocol"
                                 : "the simulation's own log should follow its protocol; rerun it");
  check_protocol(lab, d, mass_noise, o.logs[0],
                 "give the log's own step mass (--step-mass KG) or its pour start times (--step-starts T1,T2,...) if the steps "
                 "were found wrong, or compare with a simulation of the log's protocol");
  auto basis = [](const Side& s) {
    std::size_t n = s.runs.size();
    return n > 1 ? "spread over " + std::to_string(n) + " realizations" : std::string("sensor noise of one step (n = 1)");
  };
  fs::create_directories(o.out_dir);
  std::ofstream csv(o.out_dir + "/compare.csv");
  csv << "step,h_over_d,lab_n,lab_wall_norm_mean,lab_wall_norm_sd,sim_n,sim_wall_norm_mean,sim_wall_norm_sd,"
         "difference,difference_in_se,lab_wall_norm_se,sim_wall_norm_se,lab_base_norm_mean,sim_base_norm_mean,se_basis,notes\n";
  std::printf("compare: %zu lab log(s) against %zu simulated realization(s) of %s\n", o.logs.size(), sim.runs.size(),
              e.name.c_str());
  std::printf("processing: step mass %.4g kg, mean over the last %.4g s of each step, forces / (loaded mass g)\n",
              d.step_mass_kg, d.averaging_s);
  std::printf("standard errors: lab %s, simulation %s (sensor noise on a step: wall %.2g kg, base %.2g kg)\n",
              basis(lab).c_str(), basis(sim).c_str(), noise_kg[0], noise_kg[1]);
  if (lab.runs.size() < 2 || sim.runs.size() < 2)
    std::printf("note: with one realization on a side, diff/se leaves out the flow's scatter from realization to realization\n"
                "      (0.005 to 0.03 of M g per step in the paper's reference), usually the larger: emulate several realizations\n");
  const Overall all = compare_steps(lab, sim, hd, steps, noise_kg, "lab: " + basis(lab) + "; simulation: " + basis(sim), csv);
  write_metrics(all, o.out_dir);
  // Complete on disk before the plotting script reads it.
  csv.close();
  if (!csv) throw common::InputError(o.out_dir + "/compare.csv: cannot write the file");
  write_trace(o.out_dir + "/trace_lab.csv", lab.records[0], 50.0);
  write_trace(o.out_dir + "/trace_sim.csv", sim.records[0], 50.0);
  std::printf("wrote %s/compare.csv, metrics.csv, trace_lab.csv, trace_sim.csv\n", o.out_dir.c_str());
  draw_figures("scripts/plot_compare.py", o.out_dir);
  return 0;
}

Command add_compare_command(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  o->out_dir = "out/compare";
  auto* cmd = app.add_subcommand("compare", "compare lab strain-gauge logs with a simulation result (same step processing on both)");
  cmd->add_option("logs", o->logs, "lab logs, one per realization: LabVIEW .lvm or catman .csv")->required();
  cmd->add_option("--sim", o->sim_dir, "a `rig run` result directory")->required();
  cmd->add_option("--out,-o", o->out_dir, "where compare.csv, metrics.csv, traces and figures go")->capture_default_str();
  add_channel_options(cmd, o->wall, o->base, o->scale, o->csv);
  cmd->add_option("--tare", o->tare_seconds, "tare the lab channels over the first SECONDS (0: already tared)")
      ->check(kNonNegative);
  cmd->add_option("--step-mass", o->step_mass, "kg poured per step (default: the simulation's)")->check(kPositive);
  cmd->add_option("--averaging", o->averaging, "s averaged at the end of each step (default: the simulation's)")
      ->check(kPositive);
  cmd->add_option("--step-starts", o->starts, "pour start times in the lab logs, s (default: found from the pours)")
      ->delimiter(',');
  return {cmd, [o] {
            if (o->wall.empty() != o->base.empty()) throw common::InputError("rig compare: give both --wall and --base, or neither");
            return compare(*o);
          }};
}

}  // namespace rig_app
