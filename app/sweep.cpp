#include "sweep.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "sim/yaml_input.hpp"

namespace fs = std::filesystem;

namespace rig_app {

namespace {

std::atomic<bool> g_stop{false};

}  // namespace

std::string job_name(const protocols::SweepJob& j) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "p%02d/r%d", j.point + 1, j.realization);
  return buf;
}

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
      else if (c == '"') quoted = false;
      else cur += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// The job's `rig run` command line.
std::vector<std::string> job_command(const protocols::Sweep& w, const protocols::SweepJob& j, const fs::path& dir,
                                     const std::string& self_exe) {
  std::vector<std::string> a{self_exe, "run"};
  if (fs::exists(dir / "experiment.yaml")) {
    a.insert(a.end(), {"--resume", dir.string()});
  } else {
    if (!w.experiment_file.empty()) a.push_back(w.experiment_file);
    for (const auto& o : j.overrides) a.insert(a.end(), {"--set", o});
    a.insert(a.end(), {"--out", dir.string(), "--force"});
  }
  a.insert(a.end(), {"-j", "1", "-q", "--checkpoint-every", "300"});
  return a;
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid != 0) return pid;
  // The child: stops at a checkpoint when the sweep dies, whatever kills it.
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(127);
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd >= 0) {
    dup2(fd, 1);
    dup2(fd, 2);
    close(fd);
  }
  std::vector<char*> argv;
  for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  std::perror("rig sweep: exec");
  _exit(127);
}

std::string clock_text(double s) {
  const long t = std::lround(s);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  return buf;
}

}  // namespace

void write_points_csv(const protocols::Sweep& w, const fs::path& out) {
  std::ofstream f(out / "points.csv");
  f << "point";
  for (const auto& a : w.axes) f << "," << csv_field(a.key);
  f << "\n";
  for (int p = 0; p < w.points(); ++p) {
    f << p + 1;
    for (const auto& v : w.point_values(p)) f << "," << csv_field(v);
    f << "\n";
  }
  if (!f) throw sim::InputError((out / "points.csv").string() + ": cannot write the file");
}

std::vector<std::size_t> prepare_sweep_dir(const protocols::Sweep& w, const std::string& out_dir) {
  const fs::path out(out_dir);
  fs::create_directories(out / "logs");
  fs::create_directories(out / "points");
  fs::copy_file(w.file, out / "sweep.yaml", fs::copy_options::overwrite_existing);
  write_points_csv(w, out);
  const auto jobs = w.jobs();
  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < jobs.size(); ++k)
    if (!fs::exists(out / "points" / job_name(jobs[k]) / "job_done")) pending.push_back(k);
  return pending;
}

pid_t start_job(const protocols::Sweep& w, const protocols::SweepJob& j, const std::string& out_dir,
                const std::string& self_exe) {
  const fs::path out(out_dir), dir = out / "points" / job_name(j);
  fs::create_directories(dir.parent_path());
  std::string log = job_name(j);
  log[log.find('/')] = '_';
  const pid_t pid = spawn(job_command(w, j, dir, self_exe), out / "logs" / (log + ".txt"));
  if (pid < 0) throw sim::InputError("rig sweep: cannot start a job (fork failed)");
  return pid;
}

void mark_job_done(const protocols::SweepJob& j, const std::string& out_dir, double seconds) {
  std::ofstream(fs::path(out_dir) / "points" / job_name(j) / "job_done") << "finished in " << seconds << " s\n";
}

int write_sweep_summary(const protocols::Sweep& w, const std::string& out_dir) {
  // point -> step -> quantity -> values over realizations
  const char* quantities[] = {"h_over_d", "wall_force_norm", "base_force_norm", "dem_wall_norm", "dem_base_norm"};
  std::map<int, std::map<int, std::map<std::string, std::vector<double>>>> v;
  int finished = 0;
  for (const auto& j : w.jobs()) {
    const fs::path dir = fs::path(out_dir) / "points" / job_name(j);
    if (!fs::exists(dir / "job_done")) continue;
    std::ifstream f(dir / "steps.csv");
    std::string line;
    if (!std::getline(f, line)) continue;
    const auto head = split_csv_line(line);
    std::map<std::string, std::size_t> col;
    for (std::size_t c = 0; c < head.size(); ++c) col[head[c]] = c;
    ++finished;
    while (std::getline(f, line)) {
      const auto row = split_csv_line(line);
      auto num = [&](const char* k) { return std::stod(row.at(col.at(k))); };
      const int step = static_cast<int>(num("step"));
      const double m = num("loaded_mass_kg");
      auto& q = v[j.point][step];
      q["h_over_d"].push_back(num("h_over_d"));
      q["wall_force_norm"].push_back(num("wall_force_norm"));
      q["base_force_norm"].push_back(num("base_force_norm"));
      q["dem_wall_norm"].push_back(num("dem_wall_force_kg") / m);
      q["dem_base_norm"].push_back(num("dem_base_force_kg") / m);
    }
  }
  std::ofstream f(fs::path(out_dir) / "summary.csv");
  f << "point";
  for (const auto& a : w.axes) f << "," << csv_field(a.key);
  f << ",step,realizations";
  for (const char* q : quantities) f << "," << q << "_mean," << q << "_sd," << q << "_se";
  f << "\n";
  for (const auto& [p, steps] : v) {
    const auto values = w.point_values(p);
    for (const auto& [step, q] : steps) {
      f << p + 1;
      for (const auto& x : values) f << "," << csv_field(x);
      const std::size_t n = q.at("h_over_d").size();
      f << "," << step << "," << n;
      for (const char* name : quantities) {
        const auto& x = q.at(name);
        double mean = 0.0;
        for (double a : x) mean += a;
        mean /= static_cast<double>(x.size());
        double ss = 0.0;
        for (double a : x) ss += (a - mean) * (a - mean);
        char buf[96];
        if (x.size() > 1) {
          const double sd = std::sqrt(ss / static_cast<double>(x.size() - 1));
          std::snprintf(buf, sizeof buf, ",%.9g,%.6g,%.6g", mean, sd, sd / std::sqrt(static_cast<double>(x.size())));
        } else {
          std::snprintf(buf, sizeof buf, ",%.9g,,", mean);  // one realization: no spread
        }
        f << buf;
      }
      f << "\n";
    }
  }
  if (!f) throw sim::InputError((fs::path(out_dir) / "summary.csv").string() + ": cannot write the file");
  return finished;
}

int run_sweep(const protocols::Sweep& w, const std::string& out_dir, int workers, bool quiet,
              const std::string& self_exe) {
  const fs::path out(out_dir);
  const auto jobs = w.jobs();
  const std::vector<std::size_t> pending = prepare_sweep_dir(w, out_dir);
  int done = static_cast<int>(jobs.size() - pending.size());
  const int kept = done;
  if (!quiet)
    std::printf("sweep %s: %d points x %d realizations = %zu jobs, %d finished before, %d workers of 1 thread\n",
                w.file.c_str(), w.points(), w.realizations, jobs.size(), kept, workers);
  g_stop = false;
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  struct Running {
    std::size_t job;
    std::chrono::steady_clock::time_point start;
  };
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  int failed = 0;
  double job_seconds = 0.0;
  int timed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_line = t0;
  auto progress = [&](bool force) {
    const auto now = std::chrono::steady_clock::now();
    if (quiet || (!force && now - last_line < std::chrono::seconds(30))) return;
    last_line = now;
    const int left = static_cast<int>(jobs.size()) - done - failed;
    std::string eta = "unknown";
    if (timed > 0) {
      const double each = job_seconds / timed;
      eta = clock_text(each * std::ceil(static_cast<double>(left) / workers));
    }
    std::printf("sweep: %d of %zu jobs done, %zu running, %d failed; %s elapsed, about %s to go\n", done, jobs.size(),
                running.size(), failed, clock_text(std::chrono::duration<double>(now - t0).count()).c_str(), eta.c_str());
  };
  while ((next < pending.size() && !g_stop) || !running.empty()) {
    while (!g_stop && next < pending.size() && static_cast<int>(running.size()) < workers) {
      const std::size_t k = pending[next++];
      running[start_job(w, jobs[k], out_dir, self_exe)] = {k, std::chrono::steady_clock::now()};
    }
    if (g_stop)
      for (const auto& [pid, r] : running) kill(pid, SIGTERM);  // each stops at a checkpoint
    int status = 0;
    const pid_t pid = waitpid(-1, &status, g_stop ? 0 : WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      progress(false);
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const auto& job = jobs[it->second.job];
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.start).count();
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !g_stop) {
      mark_job_done(job, out_dir, secs);
      ++done;
      job_seconds += secs;
      ++timed;
      write_sweep_summary(w, out_dir);
    } else if (!g_stop) {
      ++failed;
      std::fprintf(stderr, "rig sweep: job %s failed (%s %d); its output: %s\n", job_name(job).c_str(),
                   WIFEXITED(status) ? "exit status" : "signal", WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status),
                   (out / "logs").string().c_str());
    }
    running.erase(it);
    progress(true);
  }
  const int finished = write_sweep_summary(w, out_dir);
  if (!quiet)
    std::printf("sweep: %d of %zu jobs finished (%d this run), %d failed; wrote %s\n", finished, jobs.size(),
                finished - kept, failed, (out / "summary.csv").string().c_str());
  if (g_stop) {
    std::fprintf(stderr, "rig sweep: stopped; the running jobs were checkpointed, and the same command resumes\n");
    return 130;
  }
  return failed > 0 || finished < static_cast<int>(jobs.size()) ? 1 : 0;
}

}  // namespace rig_app
