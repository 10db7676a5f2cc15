#include "run_outputs.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sys/file.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "common/yaml_reader.hpp"

namespace rig_app {

void check_output_directory(const std::string& out_dir, bool force) {
  namespace fs = std::filesystem;
  if (out_dir.empty()) throw common::InputError("--out: an empty directory name");
  std::error_code ec;
  if (!fs::exists(out_dir, ec)) return;
  if (!fs::is_directory(out_dir, ec))
    throw common::InputError("--out " + out_dir + ": exists and is not a directory");
  bool holds = false;  // anything but the lock file of an earlier run
  for (const auto& entry : fs::directory_iterator(out_dir, ec)) holds |= entry.path().filename() != ".rig.lock";
  if (!force && holds)
    throw common::InputError("--out " + out_dir + ": the directory exists and holds results; choose another --out or add --force to overwrite");
}

double estimated_output_bytes(const protocols::Experiment& e) {
  // Measured: 298 for the default two paths, plus the record files the run
  // keeps while a realization runs (3 numbers per path and sample).
  constexpr double kBytesPerRow = 300.0 + 2 * 24.0;
  const double record = e.sensors.pre_record + e.step_count() * (e.pour_duration() + e.protocol.waiting_time);
  return e.realizations * record * e.sensors.sample_rate * kBytesPerRow * (e.sensors.paths.size() / 2.0);
}

void check_free_space(const std::string& out_dir, double bytes) {
  namespace fs = std::filesystem;
  fs::path p = fs::absolute(out_dir);
  while (!p.empty() && !fs::exists(p)) p = p.parent_path();
  std::error_code ec;
  // Where the directory would be made: writable, on a writable file system.
  struct statvfs fsinfo {};
  if (::statvfs(p.c_str(), &fsinfo) == 0 && (fsinfo.f_flag & ST_RDONLY))
    throw common::InputError("--out " + out_dir + ": " + p.string() + " is on a read-only file system");
  if (::access(p.c_str(), W_OK) != 0)
    throw common::InputError("--out " + out_dir + ": cannot write into " + p.string() + " (" + std::strerror(errno) + ")");
  const fs::space_info si = fs::space(p, ec);
  if (ec) return;  // cannot tell: go on
  if (static_cast<double>(si.available) < 1.1 * bytes) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "--out %s: the acquisition files need about %.0f MB but only %.0f MB are free",
                  out_dir.c_str(), bytes / 1e6, si.available / 1e6);
    throw common::InputError(buf);
  }
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) throw std::runtime_error("cannot write " + tmp + " (" + std::strerror(errno) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path + ": " + ec.message());
}

std::string steps_csv(const std::vector<std::vector<protocols::StepResult>>& all) {
  std::string out =
      "realization,step,loaded_mass_kg,fill_height_m,h_over_d,wall_force_kg,base_force_kg,wall_force_norm,"
      "base_force_norm,dem_wall_force_kg,dem_base_force_kg,grains,release_height_m,quiet_at_s,skipped_s,"
      "check_wall_norm,check_base_norm,dem_steps,wall_seconds\n";
  char line[1024];
  for (const auto& r : all)
    for (const auto& s : r) {
      std::snprintf(line, sizeof line, "%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.9g,%.9g,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%lld,%.3f\n",
                    s.realization + 1, s.step, s.loaded_mass_kg, s.fill_height_m, s.h_over_d, s.wall_force_kg,
                    s.base_force_kg, s.wall_force_kg / s.loaded_mass_kg, s.base_force_kg / s.loaded_mass_kg,
                    s.dem_wall_force_kg, s.dem_base_force_kg, s.grains, s.release_height_m, s.quiet_at_s, s.skipped_s,
                    s.check_wall_norm, s.check_base_norm, s.dem_steps, s.wall_seconds);
      out += line;
    }
  return out;
}

std::string summary_csv(const std::vector<std::vector<protocols::StepResult>>& all_in) {
  std::vector<const std::vector<protocols::StepResult>*> all;
  for (const auto& r : all_in)
    if (!r.empty()) all.push_back(&r);
  std::string out =
      "step,realizations,loaded_mass_kg,h_over_d,wall_force_norm_mean,wall_force_norm_sd,base_force_norm_mean,"
      "base_force_norm_sd,dem_wall_force_norm_mean,dem_wall_force_norm_sd\n";
  if (all.empty()) return out;
  std::size_t complete = all[0]->size();
  for (const auto* r : all) complete = std::min(complete, r->size());
  char line[512];
  for (std::size_t s = 0; s < complete; ++s) {
    auto stats = [&](auto get) {
      double m = 0, m2 = 0;
      for (const auto* r : all) m += get((*r)[s]);
      m /= all.size();
      for (const auto* r : all) m2 += (get((*r)[s]) - m) * (get((*r)[s]) - m);
      return std::make_pair(m, all.size() > 1 ? std::sqrt(m2 / (all.size() - 1)) : 0.0);
    };
    const auto w = stats([](const protocols::StepResult& x) { return x.wall_force_kg / x.loaded_mass_kg; });
    const auto b = stats([](const protocols::StepResult& x) { return x.base_force_kg / x.loaded_mass_kg; });
    const auto dw = stats([](const protocols::StepResult& x) { return x.dem_wall_force_kg / x.loaded_mass_kg; });
    const auto m = stats([](const protocols::StepResult& x) { return x.loaded_mass_kg; });
    const auto h = stats([](const protocols::StepResult& x) { return x.h_over_d; });
    std::snprintf(line, sizeof line, "%zu,%zu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", s + 1, all.size(), m.first, h.first,
                  w.first, w.second, b.first, b.second, dw.first, dw.second);
    out += line;
  }
  return out;
}

void clear_previous_outputs(const std::string& dir) {
  namespace fs = std::filesystem;
  static const char* kFiles[] = {"steps.csv", "summary.csv", "experiment.yaml", "fig1b_trace.png", "fig1c_wall_force.png",
                                 "fig6_layers.png"};
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    bool ours = name.rfind("realization_", 0) == 0;
    for (const char* f : kFiles) ours |= name == f;
    if (ours) fs::remove_all(entry.path());
  }
}

OutputLock::OutputLock(const std::string& dir) {
  fd_ = ::open((dir + "/.rig.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw common::InputError("--out " + dir + ": cannot create its lock file (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw common::InputError("--out " + dir + ": another rig run is writing into it; wait for it to end or choose another --out");
  }
}

OutputLock::~OutputLock() { ::close(fd_); }

}  // namespace rig_app
