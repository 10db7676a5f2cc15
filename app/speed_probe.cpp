// How fast this machine runs the DEM against the machine the cost estimate's
// rates were measured on (protocols/run_cost.hpp): a short probe, one pour of
// 240 grains onto the base, timed on one thread. The ratio is cached per
// build and CPU, so that `rig sweep --estimate` costs the probe once.
#include "speed_probe.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "protocols/step_filling.hpp"

namespace rig_app {

namespace {

namespace fs = std::filesystem;

// The probe's median wall time on the calibration machine (the 2-core AMD
// EPYC of docs/campaigns.md, nothing else running), with the build the rates
// were fitted with.
constexpr double kCalibrationProbeSeconds = 2.89;

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

// The key of the cache: this executable (its size and time) and the CPU.
std::string cache_key() {
  struct stat st {};
  const bool ok = stat("/proc/self/exe", &st) == 0;
  const std::string exe = ok ? std::to_string(st.st_size) + "-" + std::to_string(st.st_mtime) : "unknown-build";
  return exe + " " + cpu_model();
}

fs::path cache_file() {
  if (const char* d = std::getenv("RIG_CACHE_DIR")) return fs::path(d) / "speed_probe.txt";
  if (const char* d = std::getenv("XDG_CACHE_HOME")) return fs::path(d) / "rig" / "speed_probe.txt";
  if (const char* h = std::getenv("HOME")) return fs::path(h) / ".cache" / "rig" / "speed_probe.txt";
  return fs::temp_directory_path() / "rig_speed_probe.txt";
}

double run_probe_once() {
  const std::vector<std::string> overrides = {
      "protocol.steps=1",         "protocol.step_mass=0.02",     "protocol.flux=0.1",       "protocol.release_height=0.05",
      "protocol.waiting_time=0.15", "protocol.averaging_window=0.05", "realizations=1",        "seed=1"};
  const auto e = protocols::load_experiment_text(protocols::reference_experiment_yaml(), "speed probe", overrides);
  const auto t0 = std::chrono::steady_clock::now();
  protocols::run_realization(e, 0, 1);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double read_cache(const fs::path& file, const std::string& key) {
  std::ifstream f(file);
  std::string k;
  double ratio = 0.0;
  return std::getline(f, k) && k == key && (f >> ratio) && ratio > 0.0 ? ratio : 0.0;
}

}  // namespace

double cached_machine_speed_ratio() {
  const double r = read_cache(cache_file(), cache_key());
  return r > 0.0 ? r : 1.0;
}

SpeedRatio machine_speed_ratio() {
  const fs::path file = cache_file();
  const std::string key = cache_key();
  if (const double r = read_cache(file, key); r > 0.0) return {r, true};
  // The faster of two runs: a busy moment makes a run slower, never faster.
  const double seconds = std::min(run_probe_once(), run_probe_once());
  const double ratio = seconds / kCalibrationProbeSeconds;
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  std::ofstream(file) << key << "\n" << ratio << "\n";
  return {ratio, false};
}

}  // namespace rig_app
