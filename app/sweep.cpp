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

#include "campaign_outputs.hpp"
#include "common/yaml_reader.hpp"
#include "protocols/experiment.hpp"
#include "run_experiment.hpp"
#include "speed_probe.hpp"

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

// The job's `rig run` command line.
std::vector<std::string> job_command(const protocols::Sweep& w, const protocols::SweepJob& j, const fs::path& dir,
                                     const std::string& self_exe) {
  std::vector<std::string> a{self_exe, "run"};
  if (fs::exists(dir / "experiment.yaml")) {
    a.insert(a.end(), {"--resume", dir.string()});
  } else {
    // The base experiment as the sweep started with it (prepare_sweep_dir).
    const fs::path base = dir.parent_path().parent_path().parent_path() / "base_experiment.yaml";
    if (!w.experiment_file.empty()) a.push_back(fs::exists(base) ? base.string() : w.experiment_file);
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


}  // namespace

std::vector<std::size_t> prepare_sweep_dir(const protocols::Sweep& w, const std::string& out_dir) {
  const fs::path out(out_dir);
  fs::create_directories(out / "logs");
  fs::create_directories(out / "points");
  fs::copy_file(w.file, out / "sweep.yaml", fs::copy_options::overwrite_existing);
  // Every job of a campaign runs the same base experiment: a copy taken when
  // the sweep starts, which a resumed sweep checks against the file (moved
  // or edited since, its later jobs would run another experiment).
  if (!w.experiment_file.empty()) {
    const fs::path base = out / "base_experiment.yaml";
    auto resolved = [](const std::string& file) {
      const std::string t = protocols::resolved_yaml(protocols::load_experiment_file(file));
      return t.substr(std::min(t.size(), t.find('\n')));  // without the line that names the file
    };
    if (!fs::exists(base)) {
      fs::copy_file(w.experiment_file, base);
    } else if (fs::exists(w.experiment_file) && resolved(w.experiment_file) != resolved(base.string())) {
      throw common::InputError(w.experiment_file + ": the experiment changed since the sweep in " + out_dir + " started (" +
                            base.string() + " holds the one it started with); restore it, or sweep into another --out");
    }
  }
  write_points_csv(w, out);
  const auto jobs = w.jobs();
  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < jobs.size(); ++k)
    if (!fs::exists(out / "points" / job_name(jobs[k]) / "job_done")) pending.push_back(k);
  return w.longest_first(pending);
}

pid_t start_job(const protocols::Sweep& w, const protocols::SweepJob& j, const std::string& out_dir,
                const std::string& self_exe) {
  const fs::path out(out_dir), dir = out / "points" / job_name(j);
  fs::create_directories(dir.parent_path());
  std::string log = job_name(j);
  log[log.find('/')] = '_';
  const pid_t pid = spawn(job_command(w, j, dir, self_exe), out / "logs" / (log + ".txt"));
  if (pid < 0) throw common::InputError("rig sweep: cannot start a job (fork failed)");
  return pid;
}

void mark_job_done(const protocols::SweepJob& j, const std::string& out_dir, double seconds) {
  std::ofstream(fs::path(out_dir) / "points" / job_name(j) / "job_done") << "finished in " << seconds << " s\n";
}

namespace {

// Measured over expected CPU time of the finished jobs in out_dir (0: none).
double finished_jobs_ratio(const protocols::Sweep& w, const fs::path& out, int& count) {
  double measured = 0.0, expected = 0.0;
  count = 0;
  for (const auto& j : w.jobs()) {
    std::ifstream f(out / "points" / job_name(j) / "job_done");
    std::string word1, word2;
    double seconds = 0.0;
    if (!(f >> word1 >> word2 >> seconds) || word1 != "finished" || seconds <= 0.0) continue;  // taken in, not run here
    measured += seconds;
    expected += j.cpu_seconds;
    ++count;
  }
  return expected > 0.0 ? measured / expected : 0.0;
}

}  // namespace

void print_sweep_estimate(const protocols::Sweep& w, int workers, const std::string& out_dir) {
  const auto jobs = w.jobs();
  std::vector<std::size_t> all(jobs.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
  // The rates are the calibration machine's: scaled by this sweep's finished
  // jobs if it has some, else by this machine's speed probe.
  int finished = 0;
  double scale = out_dir.empty() ? 0.0 : finished_jobs_ratio(w, out_dir, finished);
  std::string basis;
  char buf[300];
  if (scale > 0.0) {
    std::snprintf(buf, sizeof buf, "scaled by the %d finished job(s) in %s, which took %.2f of their expected time", finished,
                  out_dir.c_str(), scale);
    basis = buf;
  } else {
    const SpeedRatio probe = machine_speed_ratio();
    scale = probe.ratio;
    std::snprintf(buf, sizeof buf, "scaled by this machine's speed probe: %.2f of the calibration machine's time%s", scale,
                  probe.cached ? " (cached)" : "");
    basis = buf;
  }
  std::printf("%s: %d points x %d realizations = %zu jobs; expected CPU time on one thread per job, from the rates\n"
              "measured on the reference (docs/campaigns.md) with the default shortcuts, %s:\n",
              w.file.c_str(), w.points(), w.realizations, jobs.size(), basis.c_str());
  std::printf("  point  per job   jobs  CPU hours  values\n");
  double total = 0.0;
  for (int p = 0; p < w.points(); ++p) {
    const double each = scale * w.point_cpu_seconds.at(static_cast<std::size_t>(p)) / 3600.0;
    total += each * w.realizations;
    std::string values;
    const auto v = w.point_values(p);
    for (std::size_t a = 0; a < v.size(); ++a) {
      if (a) values += ' ';
      values += w.axes[a].key + "=" + v[a];
    }
    std::printf("  %5d  %9s  %4d  %9.2f  %s\n", p + 1, clock_text(each * 3600.0).c_str(), w.realizations, each * w.realizations,
                values.c_str());
  }
  // Longest first, each job to the worker that frees first.
  std::vector<double> free_at(static_cast<std::size_t>(std::max(1, workers)), 0.0);
  for (std::size_t k : w.longest_first(all)) {
    auto it = std::min_element(free_at.begin(), free_at.end());
    *it += scale * jobs[k].cpu_seconds;
  }
  std::printf("total %.2f CPU-hours; on %d workers about %s of wall time (longest jobs first)\n", total, workers,
              clock_text(*std::max_element(free_at.begin(), free_at.end())).c_str());
}

namespace {

struct RunningJob {
  std::size_t job;
  std::chrono::steady_clock::time_point start;
};

// The sweep's state while it runs, and its progress line (every 30 s, and
// when a job ends). The time to go is the expected CPU time of what is left
// (protocols/run_cost.hpp), scaled by how the finished jobs' times compared
// with their expectation.
struct SweepRun {
  SweepRun(const std::vector<protocols::SweepJob>& j, const std::vector<std::size_t>& p, int w, bool q)
      : jobs(j), pending(p), workers(w), quiet(q) {}
  const std::vector<protocols::SweepJob>& jobs;
  const std::vector<std::size_t>& pending;
  int workers;
  bool quiet;
  std::map<pid_t, RunningJob> running;
  std::size_t next = 0;
  int done = 0, failed = 0;
  double job_seconds = 0.0, job_expected = 0.0;
  double probe_ratio = cached_machine_speed_ratio();  // 1 with no probe cached
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now(), last_line = t0;

  void progress(bool force) {
    const auto now = std::chrono::steady_clock::now();
    if (quiet || (!force && now - last_line < std::chrono::seconds(30))) return;
    last_line = now;
    const double ratio = job_expected > 0.0 ? job_seconds / job_expected : probe_ratio;
    double left = 0.0;
    for (std::size_t i = next; i < pending.size(); ++i) left += ratio * jobs[pending[i]].cpu_seconds;
    for (const auto& [pid, r] : running)
      left += std::max(0.0, ratio * jobs[r.job].cpu_seconds - std::chrono::duration<double>(now - r.start).count());
    const std::string eta = clock_text(left / workers) + (job_expected > 0.0 ? "" : " (estimated)");
    std::printf("sweep: %d of %zu jobs done, %zu running, %d failed; %s elapsed, about %s to go\n", done, jobs.size(),
                running.size(), failed, clock_text(std::chrono::duration<double>(now - t0).count()).c_str(), eta.c_str());
  }

  // A job's process ended: done (and the campaign's outputs rewritten), or failed.
  void ended(const protocols::Sweep& w, const std::string& out_dir, const RunningJob& r, int status) {
    const auto& job = jobs[r.job];
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !g_stop) {
      mark_job_done(job, out_dir, secs);
      ++done;
      job_seconds += secs;
      job_expected += job.cpu_seconds;
      write_campaign_outputs(w, out_dir, false);
    } else if (!g_stop) {
      ++failed;
      std::fprintf(stderr, "rig sweep: job %s failed (%s %d); its output: %s\n", job_name(job).c_str(),
                   WIFEXITED(status) ? "exit status" : "signal", WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status),
                   (fs::path(out_dir) / "logs").string().c_str());
    }
  }
};

}  // namespace

int run_sweep(const protocols::Sweep& w, const std::string& out_dir, int workers, bool quiet,
              const std::string& self_exe) {
  const fs::path out(out_dir);
  const auto jobs = w.jobs();
  const std::vector<std::size_t> pending = prepare_sweep_dir(w, out_dir);
  SweepRun run(jobs, pending, workers, quiet);
  run.done = static_cast<int>(jobs.size() - pending.size());
  const int kept = run.done;
  if (!quiet)
    std::printf("sweep %s: %d points x %d realizations = %zu jobs, %d finished before, %d workers of 1 thread\n",
                w.file.c_str(), w.points(), w.realizations, jobs.size(), kept, workers);
  g_stop = false;
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  while ((run.next < pending.size() && !g_stop) || !run.running.empty()) {
    while (!g_stop && run.next < pending.size() && static_cast<int>(run.running.size()) < workers) {
      const std::size_t k = pending[run.next++];
      run.running[start_job(w, jobs[k], out_dir, self_exe)] = {k, std::chrono::steady_clock::now()};
    }
    if (g_stop)
      for (const auto& [pid, r] : run.running) kill(pid, SIGTERM);  // each stops at a checkpoint
    int status = 0;
    const pid_t pid = waitpid(-1, &status, g_stop ? 0 : WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      run.progress(false);
      continue;
    }
    const auto it = run.running.find(pid);
    if (it == run.running.end()) continue;
    run.ended(w, out_dir, it->second, status);
    run.running.erase(it);
    run.progress(true);
  }
  const int finished = write_campaign_outputs(w, out_dir);
  if (!quiet)
    std::printf("sweep: %d of %zu jobs finished (%d this run), %d failed; wrote %s\n", finished, jobs.size(),
                finished - kept, run.failed, (out / "summary.csv").string().c_str());
  if (g_stop) {
    std::fprintf(stderr, "rig sweep: stopped; the running jobs were checkpointed, and the same command resumes\n");
    return 130;
  }
  return run.failed > 0 || finished < static_cast<int>(jobs.size()) ? 1 : 0;
}

}  // namespace rig_app
