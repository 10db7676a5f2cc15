#include "sensors/step_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/units.hpp"
#include "sensors/signal.hpp"
#include "sensors/strain_gauge.hpp"

namespace sensors {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool has(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

// Moving average over `width` samples, centred (edges: the samples available).
std::vector<double> moving_average(const std::vector<double>& x, std::size_t width) {
  std::vector<double> prefix(x.size() + 1, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) prefix[i + 1] = prefix[i] + x[i];
  std::vector<double> y(x.size());
  const std::size_t h = width / 2;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::size_t a = i >= h ? i - h : 0, b = std::min(x.size(), i + h + 1);
    y[i] = (prefix[b] - prefix[a]) / static_cast<double>(b - a);
  }
  return y;
}

void mean_sd(const std::vector<double>& x, std::size_t a, std::size_t b, double& m, double& sd) {
  m = mean(x, a, b);
  sd = standard_deviation(x, a, b);
}

std::string describe(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + std::to_string(i + 1) + " '" + names[i] + "'";
  return s;
}

}  // namespace

ChannelRoles roles_from_names(const std::vector<std::string>& names, const std::string& source) {
  ChannelRoles r;
  for (std::size_t c = 0; c < names.size(); ++c) {
    const std::string n = lower(names[c]);
    if (!has(n, "gauge")) continue;
    if (has(n, "wall") || has(n, "tube")) r.wall.push_back(static_cast<int>(c));
    else if (has(n, "base")) r.base.push_back(static_cast<int>(c));
  }
  if (r.wall.empty() || r.base.empty())
    throw formats::LvmError(source + ": cannot tell the wall and base gauges from the channel names (" + describe(names) +
                   "); give them, e.g. --wall 1,2 --base 4,5");
  return r;
}

std::string LogChannels::where(std::size_t row) const {
  std::size_t line = 0;
  for (const auto& [first, at] : line_of_row)
    if (first <= row) line = at + (row - first);
  char buf[96];
  std::snprintf(buf, sizeof buf, "line %zu (t = %.4f s)", line, rate > 0.0 ? row / rate : 0.0);
  return buf;
}

void require_values(const LogChannels& ch, const std::vector<int>& cols, const std::string& path) {
  for (int c : cols) {
    if (c < 0 || c >= static_cast<int>(ch.columns.size())) continue;
    const auto& v = ch.columns[c];
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        throw formats::LvmError(path + ": " + ch.where(i) + ": channel " + std::to_string(c + 1) + " '" + ch.names[c] + "' has " +
                       (std::isnan(v[i]) ? "no value (an empty or NaN field: a cut or damaged log?)" : "an infinite value"));
    if (v.size() < ch.columns[0].size())
      throw formats::LvmError(path + ": channel " + std::to_string(c + 1) + " '" + ch.names[c] + "' ends at " + ch.where(v.size()) +
                     ", before the others");
  }
}

LogChannels read_log_channels(const std::string& path, const formats::CsvReadOptions& csv) {
  LogChannels out;
  const std::string ext = lower(path.size() > 4 ? path.substr(path.size() - 4) : path);
  if (ext == ".csv") {
    const formats::LvmTable t = formats::read_catman_csv(path, csv);
    out.names = t.names;
    out.units = t.units;
    out.columns = t.columns;
    out.rate = t.rate_hz;
    out.line_of_row.emplace_back(0, t.first_data_line);
  } else {
    const formats::LvmFile f = formats::read_lvm(path);
    if (f.segments.empty() || f.segments[0].channels.empty()) throw formats::LvmError(path + ": no data segment");
    for (std::size_t c = 0; c < f.segments[0].channels.size(); ++c) {
      out.names.push_back(f.segments[0].channels[c].name);
      out.units.push_back(f.segments[0].channels[c].unit);
      out.columns.push_back(f.column(c));
    }
    std::size_t row = 0;
    for (const formats::LvmSegment& seg : f.segments) {
      out.line_of_row.emplace_back(row, seg.first_data_line);
      row += seg.comments.size();
    }
    const double dx = f.segments[0].channels[0].delta_x;
    out.rate = dx > 0.0 ? 1.0 / dx : 0.0;
  }
  if (!(out.rate > 0.0) || !std::isfinite(out.rate)) throw formats::LvmError(path + ": no sample interval (Delta_X or the time column)");
  return out;
}

double kg_per_unit(const std::string& unit, double scale, const std::string& path, const std::string& role, int channel) {
  if (scale != 1.0) return scale;
  const std::string u = lower(unit);
  if (u == "n" || u == "newton" || u == "newtons") return 1.0 / common::kGravity;
  if (u == "g") return 1e-3;
  if (u.empty() || u == "kg" || u == "-") return 1.0;
  throw formats::LvmError(path + ": " + role + " channel " + std::to_string(channel + 1) + " is in '" + unit +
                 "'; give --scale (kg per unit)");
}

LoadRecord read_load_record(const std::string& path, ChannelRoles roles) {
  LogChannels ch = read_log_channels(path, roles.csv);
  const std::vector<std::string>& names = ch.names;
  const std::vector<std::vector<double>>& columns = ch.columns;
  const double rate = ch.rate;
  if (roles.wall.empty() && roles.base.empty()) {
    const ChannelRoles given = roles;
    roles = roles_from_names(names, path);
    roles.scale = given.scale;
    roles.tare_seconds = given.tare_seconds;
    roles.csv = given.csv;
  }
  require_values(ch, roles.wall, path);
  require_values(ch, roles.base, path);
  LoadRecord r;
  r.source = path;
  r.rate = rate;
  auto path_sum = [&](const std::vector<int>& cols, const char* role) {
    if (cols.empty()) throw formats::LvmError(path + ": no " + std::string(role) + " channel given");
    std::vector<double> v;
    for (int c : cols) {
      if (c < 0 || c >= static_cast<int>(columns.size()))
        throw formats::LvmError(path + ": " + role + " channel " + std::to_string(c + 1) + " does not exist (the file has " +
                       std::to_string(columns.size()) + ": " + describe(names) + ")");
      if (v.empty()) v.assign(columns[c].size(), 0.0);
      const double factor = kg_per_unit(c < static_cast<int>(ch.units.size()) ? ch.units[c] : "", roles.scale, path, role, c);
      for (std::size_t i = 0; i < v.size() && i < columns[c].size(); ++i) v[i] += factor * columns[c][i];
    }
    if (roles.tare_seconds > 0.0) {
      const std::size_t n = std::min(v.size(), static_cast<std::size_t>(roles.tare_seconds * rate));
      double m = 0.0, sd = 0.0;
      mean_sd(v, 0, n, m, sd);
      for (double& x : v) x -= m;
    }
    return v;
  };
  r.wall = path_sum(roles.wall, "wall");
  r.base = path_sum(roles.base, "base");
  for (std::size_t c = 0; c < names.size() && c < columns.size(); ++c) {
    if (names[c] != "step") continue;
    // A step runs while the channel holds its index: it ends where the index
    // changes (to the next step's, or to 0), or at the record's end.
    const std::vector<double>& m = columns[c];
    long open = 0;
    for (std::size_t i = 0; i <= m.size(); ++i) {
      const long index = i < m.size() ? std::lround(m[i]) : 0;
      if (index == open) continue;
      if (open > 0) r.marked_steps.back().second = i / rate;
      if (index > 0) r.marked_steps.emplace_back(i / rate, m.size() / rate);
      open = index;
    }
    break;
  }
  return r;
}

namespace {

// Steps at given start times (marks in the log, or --step-starts); each ends
// where the next starts.
std::vector<DetectedStep> steps_at(const std::vector<std::pair<double, double>>& windows) {
  std::vector<DetectedStep> steps;
  for (std::size_t k = 0; k < windows.size(); ++k) {
    DetectedStep s;
    s.index = static_cast<int>(k) + 1;
    s.start = windows[k].first;
    s.end = windows[k].second;
    s.filled = s.start;
    steps.push_back(s);
  }
  return steps;
}

// Plateaus: stretches where the smoothed loaded mass stays within a quarter
// step mass of where the stretch began, for at least `min_len` samples. The
// impact load during a pour and the mounts' ring-down make short excursions,
// never plateaus. Each ends where the mass left it (traced back to where it
// left the plateau's level by 3 noise sd or 2% of m_s, so the window ends
// before the first grain of the next pour lands).
struct Plateau {
  std::size_t a, b;
  double level;
};
std::vector<Plateau> plateaus_of(const std::vector<double>& smooth, double step_mass, std::size_t min_len) {
  const std::size_t n = smooth.size();
  const double band = 0.25 * step_mass;
  std::vector<Plateau> plateaus;
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a + 1;
    while (b < n && std::fabs(smooth[b] - smooth[a]) < band) ++b;
    if (b - a >= min_len) {
      // Level and noise from the plateau's third quarter: after any
      // ring-down, before the next pour's rising edge.
      double level = 0.0, noise = 0.0;
      mean_sd(smooth, a + (b - a) / 2, a + 3 * (b - a) / 4 + 1, level, noise);
      // Where it really left: the last sample within the tight band.
      const double tight = std::max(3.0 * noise, 0.02 * step_mass);
      std::size_t end = b;
      while (b < n && end > a + 1 && std::fabs(smooth[end - 1] - level) > tight) --end;
      plateaus.push_back({a, end, level});
    }
    a = b;
  }
  return plateaus;
}

// A plateau at least half a step mass above the last one is a new step; its
// window runs from where the mass settled within the band to where it leaves it.
std::vector<DetectedStep> steps_from_plateaus(const std::vector<double>& smooth, double rate, const StepDetection& d) {
  const std::size_t n = smooth.size();
  auto t_of = [&](std::size_t i) { return static_cast<double>(i) / rate; };
  const double min_plateau = d.expected_window_s > 0.0 ? d.expected_window_s / 3.0 : std::max(d.averaging_s, 1.0);
  const std::size_t min_len = std::max<std::size_t>(2, static_cast<std::size_t>(min_plateau * rate));
  const std::vector<Plateau> plateaus = plateaus_of(smooth, d.step_mass_kg, min_len);
  std::vector<DetectedStep> steps;
  double last_level = 0.0, unloaded_end = 0.0;
  bool have_base_level = false;
  for (const Plateau& p : plateaus) {
    if (!have_base_level && p.level < 0.5 * d.step_mass_kg) {  // the unloaded pre-record
      last_level = p.level;
      unloaded_end = t_of(p.b);
      have_base_level = true;
      continue;
    }
    have_base_level = true;
    if (p.level - last_level < 0.5 * d.step_mass_kg) {
      if (!steps.empty()) steps.back().end = t_of(p.b);  // the same step (ring-down, drift)
      continue;
    }
    DetectedStep st;
    st.index = static_cast<int>(steps.size()) + 1;
    st.filled = t_of(p.a);
    st.start = steps.empty() ? unloaded_end : steps.back().end;
    st.end = t_of(p.b);
    steps.push_back(st);
    last_level = p.level;
  }
  // The last step's window runs to the end of the record.
  if (!steps.empty() && plateaus.back().b + min_len >= n) steps.back().end = t_of(n);
  return steps;
}

// A step's averaging window, its means and what looks wrong about it.
void measure_step(const LoadRecord& r, const StepDetection& d, std::vector<DetectedStep>& steps, std::size_t k, std::size_t n) {
  auto i_of = [&](double t) { return std::min(n, static_cast<std::size_t>(std::max(0.0, std::round(t * r.rate)))); };
  DetectedStep& s = steps[k];
  if (!d.starts.empty()) s.end = k + 1 < steps.size() ? steps[k + 1].start : static_cast<double>(n) / r.rate;
  s.average_from = std::max(s.filled, s.end - d.averaging_s);
  s.loaded_mass = s.index * d.step_mass_kg;
  const std::size_t a = i_of(s.average_from), b = i_of(s.end);
  mean_sd(r.wall, a, b, s.wall_mean, s.wall_sd);
  mean_sd(r.base, a, b, s.base_mean, s.base_sd);
  s.measured_mass = s.base_mean - s.wall_mean;
  std::ostringstream note;
  if (s.end - s.filled < d.averaging_s) note << "window after the pour " << s.end - s.filled << " s is shorter than the averaging " << d.averaging_s << " s; ";
  if (d.expected_window_s > 0.0 && k > 0 && k + 1 < steps.size() &&
      std::fabs((s.end - steps[k - 1].end) - d.expected_window_s) > 0.1 * d.expected_window_s)
    note << "step lasted " << s.end - steps[k - 1].end << " s, expected " << d.expected_window_s << " s; ";
  if (std::fabs(s.measured_mass - s.loaded_mass) > 0.5 * d.step_mass_kg) note << "measured mass " << s.measured_mass << " kg is far from the loaded " << s.loaded_mass << " kg; ";
  s.note = note.str();
}

}  // namespace

std::vector<DetectedStep> analyse_steps(const LoadRecord& r, const StepDetection& d) {
  const std::size_t n = std::min(r.wall.size(), r.base.size());
  if (n == 0) throw formats::LvmError(r.source + ": the record is empty");
  if (!(d.step_mass_kg > 0.0)) throw formats::LvmError(r.source + ": the step mass must be positive to find the steps");
  std::vector<DetectedStep> steps;
  if (d.starts.empty() && d.use_marks && !r.marked_steps.empty()) {
    steps = steps_at(r.marked_steps);
  } else if (!d.starts.empty()) {
    std::vector<std::pair<double, double>> windows;
    for (double t : d.starts) windows.emplace_back(t, 0.0);
    steps = steps_at(windows);
  } else {
    std::vector<double> mass(n);
    for (std::size_t i = 0; i < n; ++i) mass[i] = r.base[i] - r.wall[i];
    // Smoothing well below a step's length (short test fills have sub-second steps).
    const double smoothing = d.expected_window_s > 0.0 ? std::min(d.smoothing_s, 0.05 * d.expected_window_s) : d.smoothing_s;
    const std::vector<double> smooth = moving_average(mass, std::max<std::size_t>(1, static_cast<std::size_t>(smoothing * r.rate)));
    steps = steps_from_plateaus(smooth, r.rate, d);
  }
  if (steps.empty())
    throw formats::LvmError(r.source + ": no filling step found (the loaded mass, base minus wall, never settled half a step mass " +
                   std::to_string(d.step_mass_kg) + " kg above its previous level)");
  for (std::size_t k = 0; k < steps.size(); ++k) measure_step(r, d, steps, k, n);
  return steps;
}

}  // namespace sensors
