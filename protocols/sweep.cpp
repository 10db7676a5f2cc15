#include "protocols/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/yaml_reader.hpp"
#include "protocols/run_cost.hpp"

namespace protocols {

namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// Any YAML value in flow style on one line, as --set takes it.
std::string flow_text(const YAML::Node& n) {
  YAML::Emitter em;
  em.SetSeqFormat(YAML::Flow);
  em.SetMapFormat(YAML::Flow);
  em << n;
  return em.c_str();
}

// A `set:` map (key.path: value) as key=value strings; a value may be any
// YAML (a scalar, a list, a map), written back in flow style.
std::vector<std::string> assignments(const common::YamlReader& r, const YAML::Node& set, const std::string& path) {
  r.expect_map(set, path);
  std::vector<std::string> out;
  for (const auto& kv : set) {
    const std::string key = kv.first.as<std::string>();
    out.push_back(key + "=" + flow_text(kv.second));
  }
  return out;
}

SweepAxis read_cases(const common::YamlReader& r, const YAML::Node& a, const std::string& path) {
  const YAML::Node c = a["cases"];
  const std::string cp = path + ".cases";
  r.expect_map(c, cp);
  if (c.size() == 0) r.fail(c, cp, "an axis needs at least one case");
  SweepAxis axis;
  axis.key = "case";
  for (const auto& kv : c) {
    const std::string name = kv.first.as<std::string>();
    if (name.empty() || name.find_first_of(",\"\n") != std::string::npos)
      r.fail(kv.first, cp, "case name '" + name + "'; allowed: a name without commas or quotes");
    for (const auto& v : axis.values)
      if (v == name) r.fail(kv.first, cp, "case '" + name + "' is given twice");
    axis.values.push_back(name);
    axis.cases.push_back(kv.second.IsNull() ? std::vector<std::string>{} : assignments(r, kv.second, cp + "." + name));
  }
  return axis;
}

SweepAxis read_axis(const common::YamlReader& r, const YAML::Node& a, const std::string& path) {
  r.expect_map(a, path);
  r.check_keys(a, path, {"key", "values", "range", "cases"});
  if (a["cases"].IsDefined()) {
    if (a["key"].IsDefined() || a["values"].IsDefined() || a["range"].IsDefined())
      r.fail(a, path, "a cases axis takes cases: {NAME: {key: value, ...}, ...} alone (no key, values or range)");
    return read_cases(r, a, path);
  }
  SweepAxis axis;
  axis.key = r.string(r.require(a, "key", path), path + ".key");
  if (axis.key.empty() || axis.key.find('=') != std::string::npos)
    r.fail(a["key"], path + ".key", "expected an experiment key path such as tube.roughness");
  const bool has_values = a["values"].IsDefined(), has_range = a["range"].IsDefined();
  if (has_values == has_range) r.fail(a, path, "give either values: [...] or range: {from, to, step}");
  if (has_values) {
    const YAML::Node v = a["values"];
    r.expect_sequence(v, path + ".values");
    if (v.size() == 0) r.fail(v, path + ".values", "an axis needs at least one value");
    for (std::size_t i = 0; i < v.size(); ++i) axis.values.push_back(flow_text(v[i]));
  } else {
    const YAML::Node g = a["range"];
    const std::string gp = path + ".range";
    r.expect_map(g, gp);
    r.check_keys(g, gp, {"from", "to", "step"});
    const double from = r.number(r.require(g, "from", gp), gp + ".from", {});
    const double to = r.number(r.require(g, "to", gp), gp + ".to", {});
    const double step = r.number(r.require(g, "step", gp), gp + ".step", common::positive(""));
    if (to < from) r.fail(g, gp, "to (" + number_text(to) + ") is below from (" + number_text(from) + ")");
    const double n = std::floor((to - from) / step * (1.0 + 1e-12) + 1e-9) + 1.0;
    if (n > 10000) r.fail(g, gp, "more than 10000 values; allowed: at most 10000");
    for (int k = 0; k < static_cast<int>(n); ++k) axis.values.push_back(number_text(from + k * step));
  }
  return axis;
}

}  // namespace

std::vector<std::string> SweepAxis::overrides(std::size_t i) const {
  if (is_cases()) return cases[i];
  return {key + "=" + values[i]};
}

int Sweep::points() const {
  if (axes.empty()) return 1;
  if (zip) return static_cast<int>(axes.front().values.size());
  int n = 1;
  for (const auto& a : axes) n *= static_cast<int>(a.values.size());
  return n;
}

std::vector<std::string> Sweep::point_values(int p) const {
  std::vector<std::string> v(axes.size());
  // Grid: the last axis varies fastest.
  for (int a = static_cast<int>(axes.size()) - 1; a >= 0; --a) {
    const int n = static_cast<int>(axes[a].values.size());
    v[a] = axes[a].values[zip ? p : p % n];
    if (!zip) p /= n;
  }
  return v;
}

std::vector<std::string> Sweep::point_overrides(int p) const {
  std::vector<std::string> o = common;
  int q = p;
  std::vector<std::size_t> index(axes.size());
  for (int a = static_cast<int>(axes.size()) - 1; a >= 0; --a) {
    const int n = static_cast<int>(axes[a].values.size());
    index[a] = static_cast<std::size_t>(zip ? p : q % n);
    if (!zip) q /= n;
  }
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const auto more = axes[a].overrides(index[a]);
    o.insert(o.end(), more.begin(), more.end());
  }
  return o;
}

std::vector<SweepJob> Sweep::jobs() const {
  std::vector<SweepJob> out;
  for (int p = 0; p < points(); ++p) {
    const auto overrides = point_overrides(p);
    for (int k = 1; k <= realizations; ++k) {
      SweepJob j;
      j.point = p;
      j.realization = k;
      j.seed = seed + k - 1;
      j.overrides = overrides;
      if (static_cast<std::size_t>(p) < point_cpu_seconds.size()) j.cpu_seconds = point_cpu_seconds[static_cast<std::size_t>(p)];
      j.overrides.push_back("realizations=1");
      j.overrides.push_back("seed=" + std::to_string(j.seed));
      out.push_back(std::move(j));
    }
  }
  return out;
}

std::vector<std::size_t> Sweep::longest_first(const std::vector<std::size_t>& subset) const {
  const auto all = jobs();
  std::vector<std::size_t> out = subset;
  std::stable_sort(out.begin(), out.end(), [&](std::size_t a, std::size_t b) {
    if (all[a].cpu_seconds != all[b].cpu_seconds) return all[a].cpu_seconds > all[b].cpu_seconds;
    return all[a].realization < all[b].realization;
  });
  return out;
}

bool is_sweep(const std::string& text) { return has_top_level_key(text, "sweep"); }

Sweep load_sweep_file(const std::string& path, ExperimentLoader load_base) {
  const common::YamlReader r(path);
  const YAML::Node root = r.parse(common::read_text_file(path));
  r.expect_map(root, "(top level)");
  r.check_keys(root, "(top level)", {"sweep"});
  const YAML::Node s = r.require(root, "sweep", "(top level)");
  r.expect_map(s, "sweep");
  r.check_keys(s, "sweep", {"experiment", "set", "axes", "combine", "realizations", "seed"});
  Sweep w;
  w.file = path;
  if (s["experiment"].IsDefined()) {
    const std::string f = r.string(s["experiment"], "sweep.experiment");
    const std::filesystem::path p(f);
    w.experiment_file = p.is_absolute() ? f : (std::filesystem::path(path).parent_path() / p).string();
    if (!std::filesystem::is_regular_file(w.experiment_file))
      r.fail(s["experiment"], "sweep.experiment", "no such file: " + w.experiment_file);
  }
  if (s["set"].IsDefined()) w.common = assignments(r, s["set"], "sweep.set");
  if (s["axes"].IsDefined()) {
    r.expect_sequence(s["axes"], "sweep.axes");
    for (std::size_t i = 0; i < s["axes"].size(); ++i)
      w.axes.push_back(read_axis(r, s["axes"][i], "sweep.axes[" + std::to_string(i) + "]"));
  }
  if (s["combine"].IsDefined()) {
    const std::string c = r.string(s["combine"], "sweep.combine");
    if (c != "grid" && c != "zip") r.fail(s["combine"], "sweep.combine", "'" + c + "'; allowed: grid, zip");
    w.zip = c == "zip";
  }
  if (w.zip)
    for (std::size_t i = 1; i < w.axes.size(); ++i)
      if (w.axes[i].values.size() != w.axes[0].values.size())
        r.fail(s["axes"][i], "sweep.axes[" + std::to_string(i) + "]",
               "combine: zip needs axes of one length; this one has " + std::to_string(w.axes[i].values.size()) +
                   " values, axes[0] has " + std::to_string(w.axes[0].values.size()));
  if (s["realizations"].IsDefined())
    w.realizations = static_cast<int>(r.integer(s["realizations"], "sweep.realizations", 1, 1000));
  if (s["seed"].IsDefined()) w.seed = r.integer(s["seed"], "sweep.seed", 0, 1000000000000LL);
  if (w.points() > 100000) r.fail(s["axes"], "sweep.axes", "more than 100000 points; allowed: at most 100000");

  // Every point must load: a key that does not exist or a value out of its
  // range is refused here, at the axis that brings it.
  try {
    load_base(w.experiment_file, w.common);
  } catch (const common::InputError& e) {
    r.fail(s["set"].IsDefined() ? s["set"] : s, "sweep.set", e.what());
  }
  for (int p = 0; p < w.points(); ++p) {
    const auto values = w.point_values(p);
    try {
      w.point_cpu_seconds.push_back(estimate_run_cost(load_base(w.experiment_file, w.point_overrides(p))).seconds);
    } catch (const common::InputError& e) {
      // Blamed on the axis the message names (the last such), else on the first.
      const std::string msg = e.what();
      std::size_t a = 0;
      for (std::size_t k = 0; k < w.axes.size(); ++k) {
        const std::size_t i = static_cast<std::size_t>(std::find(w.axes[k].values.begin(), w.axes[k].values.end(), values[k]) -
                                                       w.axes[k].values.begin());
        for (const auto& o : w.axes[k].overrides(i))
          if (msg.find(o.substr(0, o.find('='))) != std::string::npos) a = k;
      }
      std::string point;
      for (std::size_t k = 0; k < w.axes.size(); ++k) point += (k ? ", " : "") + w.axes[k].key + " = " + values[k];
      r.fail(s["axes"][a], "sweep.axes[" + std::to_string(a) + "] (point " + std::to_string(p + 1) + ": " + point + ")",
             msg);
    }
  }
  return w;
}

}  // namespace protocols
