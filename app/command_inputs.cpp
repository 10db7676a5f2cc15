#include "command_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <omp.h>

#include "common/yaml_reader.hpp"
#include "protocols/experiment_checks.hpp"

namespace rig_app {

std::string input_text(const std::string& file) {
  return file.empty() ? std::string(protocols::reference_experiment_yaml()) : common::read_text_file(file);
}

namespace {

protocols::Experiment load_experiment_as_given(const std::string& file, const std::vector<std::string>& overrides) {
  if (file.empty())
    return protocols::load_experiment_text(protocols::reference_experiment_yaml(), protocols::reference_experiment_name(),
                                           overrides);
  return protocols::load_experiment_file(file, overrides);
}

// "file:line:col: key: ..." becomes "key (file:line:col): ...", the place
// kept only when it is a line of the file (an unknown key has none).
std::string blame_text(const std::string& file, std::string m) {
  const std::size_t colon = m.find(": ");
  if (colon == std::string::npos || m.rfind(file.empty() ? "<" : file, 0) != 0) return m;
  const std::string where = m.substr(0, colon), rest = m.substr(colon + 2);
  const std::size_t key_end = rest.find(": ");
  const std::string at = where.size() > file.size() && !file.empty() ? " (" + where + ")" : "";
  return key_end == std::string::npos ? rest + at : rest.substr(0, key_end) + at + rest.substr(key_end);
}

}  // namespace

protocols::Experiment load_experiment(const std::string& file, const std::vector<std::string>& overrides) {
  try {
    return load_experiment_as_given(file, overrides);
  } catch (const common::InputError& all) {
    if (overrides.empty()) throw;
    const std::string text = all.what();
    for (const auto& o : overrides)
      if (text.rfind("--set " + o, 0) == 0) throw;  // already names it
    try {
      load_experiment_as_given(file, {});
    } catch (const common::InputError&) {
      throw all;  // the file itself is wrong
    }
    for (const auto& o : overrides) {
      try {
        load_experiment_as_given(file, {o});
      } catch (const common::InputError& one) {
        throw common::InputError("--set " + o + ": " + blame_text(file, one.what()));
      }
    }
    throw common::InputError("the --set arguments together: " + text);
  }
}

void add_set_option(CLI::App* cmd, std::vector<std::string>& overrides) {
  cmd->add_option("--set", overrides, "override an experiment field: key.path=value (repeatable)");
}

void refuse_overrides_for_scene(const std::vector<std::string>& overrides) {
  if (!overrides.empty()) throw common::InputError("--set applies to experiment files (with a protocol section), not to scenes");
}

sim::Scene load_scene(const std::string& file) { return sim::load_scene_file(file, {"sensors"}); }

std::optional<rig::AcquisitionSpec> acquisition_of(const sim::Scene& s) {
  const auto section = s.other_sections.find("sensors");
  if (section == s.other_sections.end()) return std::nullopt;
  const common::YamlReader r(s.source);
  rig::AcquisitionSpec a = rig::read_acquisition(r, section->second);
  for (const auto& ps : a.paths) {
    bool found = false;
    for (const auto& w : s.walls) found = found || w.name == ps.path.wall;
    if (!found)
      r.fail(section->second, "sensors.paths",
             "load path '" + ps.path.name + "' reads wall '" + ps.path.wall + "', which the scene does not define");
  }
  return a;
}

std::string shipped_path(const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "rig" / relative;
    if (fs::exists(installed, ec)) return installed.string();
  }
  const fs::path source = fs::path(RIG_SOURCE_DIR) / relative;
  return fs::exists(source, ec) ? source.string() : "";
}

void draw_figures(const std::string& script, const std::string& dir, bool quiet) {
  const std::string path = shipped_path(script);
  if (path.empty()) {
    std::fprintf(stderr, "rig: note: %s is neither beside the program nor in its source tree; no figures drawn\n",
                 script.c_str());
    return;
  }
  const std::string cmd = "/usr/bin/python3 '" + path + "' '" + dir + "'" + (quiet ? " > /dev/null" : "");
  if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "rig: note: the figures could not be drawn (%s)\n", cmd.c_str());
}

int all_cores() { return std::max(1, omp_get_num_procs()); }

void print_warnings(const protocols::Experiment& e) {
  for (const std::string& w : protocols::experiment_warnings(e)) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

void describe_scene(const sim::Scene& s) {
  const sim::TimestepBound b = s.bound();
  std::printf("scene        %s\n", s.source.c_str());
  std::printf("particles    %zu\n", s.particles.size());
  std::printf("walls        %zu\n", s.walls.size());
  std::printf("duration     %g s\n", s.duration);
  std::printf("contact law  %s\n", sim::contact_law_name(s.law));
  std::printf("time step    %g s (%s); stable bound %g s set by the %s\n", s.effective_timestep(),
              s.timestep ? "given" : "automatic", b.stable, b.limiting.c_str());
  std::printf("             Rayleigh time %g s, Hertz time %g s\n", b.rayleigh, b.hertz);
}

namespace {
// CLI11's own checks print the largest double in full; these say the bound.
CLI::Validator bound_check(bool strict) {
  return CLI::Validator(
      [strict](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !std::isfinite(x)) return "'" + v + "' is not a number";
        if (strict ? !(x > 0.0) : !(x >= 0.0))
          return std::string("must be ") + (strict ? "above 0" : "0 or more") + ", not " + v;
        return "";
      },
      strict ? "> 0" : ">= 0");
}
}  // namespace

const CLI::Validator kPositive = bound_check(true), kNonNegative = bound_check(false);

void add_channel_options(CLI::App* cmd, std::vector<int>& wall, std::vector<int>& base, double& scale,
                         formats::CsvReadOptions& csv) {
  cmd->add_option("--wall", wall, "1-based channel numbers of the wall gauges (default: from the channel names)")
      ->delimiter(',')->check(kPositive);
  cmd->add_option("--base", base, "1-based channel numbers of the base gauges (default: from the channel names)")
      ->delimiter(',')->check(kPositive);
  cmd->add_option("--scale", scale, "kg per unit of the lab channels")->capture_default_str();
  // A catman CSV's layout is found from the file; these settle what it cannot tell.
  auto one_char = [](char& out, const char* allowed) {
    return [&out, allowed](const std::string& v) {
      const std::string s = v == "tab" ? std::string("\t") : v;
      if (s.size() != 1 || std::string(allowed).find(s[0]) == std::string::npos)
        throw CLI::ValidationError(std::string("must be one of ") +
                                   (std::string(allowed).find('\t') != std::string::npos ? "';', ',', tab" : "'.', ','") +
                                   ", not '" + v + "'");
      out = s[0];
    };
  };
  cmd->add_option_function<std::string>("--separator", one_char(csv.separator, ";,\t"),
                                         "catman CSV field separator: ';', ',' or tab (default: from the file)");
  cmd->add_option_function<std::string>("--decimal", one_char(csv.decimal_separator, ".,"),
                                         "catman CSV decimal separator: '.' or ',' (default: from the numbers)");
}

}  // namespace rig_app
