// `rig plan --campaign DIR`: the seed scatter a finished campaign measured,
// step by step, and the realizations a simulation or a lab needs to resolve
// a difference of the wall force at a stated confidence and power.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/statistics.hpp"
#include "common/yaml_reader.hpp"
#include "lab_formats/lvm.hpp"
#include "plan.hpp"
#include "rig/step_noise.hpp"

namespace rig_app {

namespace {

namespace fs = std::filesystem;

// One row of a campaign's summary.csv: a point's step over its realizations.
struct StepScatter {
  int point = 0, step = 0, n = 0;
  std::string label;  // the point's axis values
  double h_over_d = 0, dem_mean = 0, dem_sd = NAN, gauge_mean = 0, gauge_sd = NAN;
};

fs::path summary_file(const std::string& campaign) {
  const fs::path p(campaign);
  if (fs::is_directory(p)) return p / "summary.csv";
  if (p.extension() == ".h5")
    return p.parent_path() / "summary.csv";  // campaign.h5 and summary.csv are written together
  return p;
}

std::vector<StepScatter> read_summary(const fs::path& file) {
  std::ifstream f(file);
  if (!f) throw common::InputError(file.string() + ": cannot read the campaign's summary (give a rig sweep --out directory or its summary.csv)");
  std::string line;
  if (!std::getline(f, line)) throw common::InputError(file.string() + ": empty file");
  const auto header = formats::split_csv_fields(line, ',');
  auto col = [&](const std::string& name) {
    for (std::size_t c = 0; c < header.size(); ++c)
      if (header[c] == name) return c;
    throw common::InputError(file.string() + ":1: no column '" + name + "' (not a summary.csv of rig sweep)");
  };
  const std::size_t point = col("point"), step = col("step"), n = col("realizations"), hd = col("h_over_d_mean"),
                    dm = col("dem_wall_norm_mean"), ds = col("dem_wall_norm_sd"), gm = col("wall_force_norm_mean"),
                    gs = col("wall_force_norm_sd");
  std::vector<StepScatter> rows;
  for (int at = 2; std::getline(f, line); ++at) {
    if (line.empty()) continue;
    const auto v = formats::split_csv_fields(line, ',');
    if (v.size() != header.size())
      throw common::InputError(file.string() + ":" + std::to_string(at) + ": " + std::to_string(v.size()) + " fields, the header has " +
                               std::to_string(header.size()));
    auto number = [&](std::size_t c) { return v[c].empty() ? NAN : std::strtod(v[c].c_str(), nullptr); };
    StepScatter s;
    s.point = std::atoi(v[point].c_str());
    s.step = std::atoi(v[step].c_str());
    s.n = std::atoi(v[n].c_str());
    for (std::size_t c = point + 1; c < step; ++c) s.label += (s.label.empty() ? "" : " ") + v[c];
    if (s.label.empty()) s.label = "point " + v[point];
    s.h_over_d = number(hd);
    s.dem_mean = number(dm);
    s.dem_sd = number(ds);
    s.gauge_mean = number(gm);
    s.gauge_sd = number(gs);
    rows.push_back(s);
  }
  if (rows.empty()) throw common::InputError(file.string() + ": no finished job yet (the summary has no rows)");
  return rows;
}

// The sd pooled over the points of one step, with its degrees of freedom.
struct Pooled {
  double sd = NAN;
  int dof = 0;
};

Pooled pool(const std::vector<const StepScatter*>& rows) {
  double ss = 0.0;
  Pooled p;
  for (const auto* r : rows) {
    const double sd = r->dem_sd;
    if (r->n < 2 || std::isnan(sd)) continue;
    ss += (r->n - 1) * sd * sd;
    p.dof += r->n - 1;
  }
  if (p.dof > 0) p.sd = std::sqrt(ss / p.dof);
  return p;
}

std::string count_text(int n) { return n > 0 ? std::to_string(n) : ">100000"; }

}  // namespace

namespace {

// What the plan says, on the terminal and into campaign_plan.md.
struct Report {
  std::ostringstream md;
  char buf[1024];
  void say(const char* s) {
    std::fputs(s, stdout);
    md << s;
  }
};

using ByStep = std::map<int, std::vector<const StepScatter*>>;

void report_scatter(Report& out, const ByStep& by_step, const std::string& out_dir) {
  out.say("## Seed scatter per step\n\n| step | point | h/d | n | DEM mean | DEM sd | gauges mean | gauges sd |\n"
          "|---:|---|---:|---:|---:|---:|---:|---:|\n");
  std::ofstream scatter_csv(fs::path(out_dir) / "campaign_scatter.csv");
  scatter_csv << "step,point,h_over_d,realizations,dem_wall_norm_mean,dem_wall_norm_sd,wall_force_norm_mean,wall_force_norm_sd\n";
  for (const auto& [step, rs] : by_step)
    for (const auto* r : rs) {
      std::snprintf(out.buf, sizeof out.buf, "| %d | %s | %.1f | %d | %+.4f | %.4f | %+.4f | %.4f |\n", step, r->label.c_str(),
                    r->h_over_d, r->n, r->dem_mean, r->dem_sd, r->gauge_mean, r->gauge_sd);
      out.say(out.buf);
      scatter_csv << step << "," << r->point << "," << r->h_over_d << "," << r->n << "," << r->dem_mean << "," << r->dem_sd << ","
                  << r->gauge_mean << "," << r->gauge_sd << "\n";
    }
}

// What to resolve: the given difference between two configurations; else the
// campaign's own difference, point 2 - point 1; with one point, its wall
// force against zero.
struct Question {
  bool two_sample = false, measured = false;
  int first = 0, second = 0;
};

// One step's row of the realizations-needed table.
void needed_row(Report& out, std::ofstream& csv, int step, const std::vector<const StepScatter*>& rs, const Question& q,
                const protocols::Experiment& e, const PlanOptions& o, double noise_kg) {
  const StepScatter* a = nullptr;
  const StepScatter* b = nullptr;
  for (const auto* r : rs) {
    if (r->point == q.first) a = r;
    if (r->point == q.second) b = r;
  }
  if (!a || (q.measured && !b)) return;
  const double delta = o.difference > 0.0 ? o.difference : q.measured ? b->dem_mean - a->dem_mean : a->dem_mean;
  double t = NAN, dof = NAN;
  if (q.measured && a->n >= 2 && b->n >= 2) {
    const double se_a = a->dem_sd / std::sqrt(a->n), se_b = b->dem_sd / std::sqrt(b->n);
    t = delta / std::hypot(se_a, se_b);
    dof = common::welch_dof(se_a, a->n, se_b, b->n);
  }
  const Pooled dem = pool(rs);
  const double noise = noise_kg / (step * e.step_mass());
  const double upper = dem.dof > 0 ? dem.sd * std::sqrt(dem.dof / common::chi_square_quantile(0.1, dem.dof)) : NAN;
  auto need = [&](double sd) {
    return std::isnan(sd) ? std::string("?")
                          : count_text(common::realizations_needed(sd, std::fabs(delta), o.confidence, o.power, q.two_sample));
  };
  const std::string sim = need(dem.sd), sim_up = need(upper), lab = need(std::hypot(dem.sd, noise)),
                    lab_up = need(std::hypot(upper, noise));
  char welch[64] = "";
  if (q.measured && std::isnan(t)) std::snprintf(welch, sizeof welch, " ? |");
  else if (q.measured) std::snprintf(welch, sizeof welch, " %+.2f (%.1f) |", t, dof);
  std::snprintf(out.buf, sizeof out.buf, "| %d | %.1f | %+.4f |%s %.4f (%d) | %.4f | %s | %s | %s | %s |\n", step, a->h_over_d, delta,
                welch, dem.sd, dem.dof, noise, sim.c_str(), sim_up.c_str(), lab.c_str(), lab_up.c_str());
  out.say(out.buf);
  csv << step << "," << a->h_over_d << "," << delta << "," << t << "," << dof << "," << dem.sd << "," << dem.dof << "," << noise
      << "," << sim << "," << sim_up << "," << lab << "," << lab_up << "\n";
}

void report_needed(Report& out, const ByStep& by_step, std::map<int, std::string>& points, const protocols::Experiment& e,
                   const PlanOptions& o, double noise_kg) {
  Question q;
  q.two_sample = o.difference > 0.0 || points.size() >= 2;
  q.measured = q.two_sample && o.difference <= 0.0;
  q.first = points.begin()->first;
  q.second = points.size() >= 2 ? std::next(points.begin())->first : q.first;
  if (o.difference > 0.0)
    std::snprintf(out.buf, sizeof out.buf, "\n## Realizations needed\n\nTo tell two configurations apart by %.4g of M g", o.difference);
  else if (q.two_sample)
    std::snprintf(out.buf, sizeof out.buf, "\n## Realizations needed\n\nTo resolve the difference this campaign measured, %s - %s,",
                  points[q.second].c_str(), points[q.first].c_str());
  else
    std::snprintf(out.buf, sizeof out.buf, "\n## Realizations needed\n\nTo show that %s's wall force differs from zero",
                  points[q.first].c_str());
  out.say(out.buf);
  std::snprintf(out.buf, sizeof out.buf,
                " at %.0f %% confidence (two-sided) with %.0f %% power, by a t test: realizations%s. The DEM's scatter is pooled "
                "over the points of the step (df: its degrees of freedom); a lab adds its gauges' noise on a step value "
                "(the sensor model of %s: white, 1/f and mains noise through the gauge chain, against the tare). \"at 90 %%\" "
                "uses the scatter at its one-sided 90 %% upper bound, since a few seeds can underestimate it.\n\n",
                100 * o.confidence, 100 * o.power, q.two_sample ? " per configuration" : "", e.name.c_str());
  out.say(out.buf);
  out.say(q.measured ? "| step | h/d | difference | Welch t (df) | DEM sd (df) | sensor noise | simulation n | at 90 % | lab n | at 90 % |\n"
                       "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
                     : "| step | h/d | difference | DEM sd (df) | sensor noise | simulation n | at 90 % | lab n | at 90 % |\n"
                       "|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::ofstream needed_csv(fs::path(o.out_dir) / "campaign_needed.csv");
  needed_csv << "step,h_over_d,difference,welch_t,welch_dof,dem_sd,dem_dof,sensor_noise_norm,sim_needed,sim_needed_upper90,"
                "lab_needed,lab_needed_upper90\n";
  for (const auto& [step, rs] : by_step) needed_row(out, needed_csv, step, rs, q, e, o, noise_kg);
}

}  // namespace

int plan_campaign(const std::string& campaign, const protocols::Experiment& e, const PlanOptions& o) {
  const fs::path file = summary_file(campaign);
  const auto rows = read_summary(file);
  ByStep by_step;
  std::map<int, std::string> points;
  for (const auto& r : rows) {
    by_step[r.step].push_back(&r);
    points[r.point] = r.label;
  }
  fs::create_directories(o.out_dir);
  Report out;
  // The gauges' noise alone on a step value, from the experiment's sensors.
  const rig::PathSensors* wall = nullptr;
  for (const auto& ps : e.sensors.paths)
    if (ps.path.role() == rig::PathRole::Tube && !wall) wall = &ps;
  const double step_time = e.pour_duration() + e.protocol.waiting_time;
  const double noise_kg =
      wall ? rig::step_noise_sd(e.sensors, *wall, e.step_count(), step_time, e.protocol.averaging_window, 4) : 0.0;
  std::snprintf(out.buf, sizeof out.buf,
                "# Plan from a campaign: %s\n\n%zu point(s), steps %d-%d. The seed scatter is the standard deviation of a step's "
                "value between realizations: of the DEM's wall force (what a simulation sees) and of the gauges' (what a lab "
                "sees: the same flow plus the sensor noise). Forces are F_w,z / (M g).\n\n",
                file.string().c_str(), points.size(), by_step.begin()->first, by_step.rbegin()->first);
  out.say(out.buf);
  report_scatter(out, by_step, o.out_dir);
  report_needed(out, by_step, points, e, o, noise_kg);
  out.say("\nA step whose scatter has few degrees of freedom (2-4 from 3 seeds per point) gives a count that is itself uncertain "
          "by about a factor of 2; the \"at 90 %\" column is the safer plan.\n");
  std::ofstream(fs::path(o.out_dir) / "campaign_plan.md") << out.md.str();
  std::printf("\nwrote %s/campaign_plan.md, campaign_scatter.csv and campaign_needed.csv\n", o.out_dir.c_str());
  return 0;
}

}  // namespace rig_app
