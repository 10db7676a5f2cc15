// rig sweep on a cluster: under mpirun (rank 0 hands out the jobs, the
// others run them) and as a Slurm job array (one array task per job).
#include <mpi.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "campaign_outputs.hpp"
#include "common/yaml_reader.hpp"
#include "sweep.hpp"

namespace rig_app {

namespace {
constexpr int kAsk = 1;    // worker -> rank 0: my last job's exit status (or -1: none yet), send me the next
constexpr int kJob = 2;    // rank 0 -> worker: a job's index, or -1: no more
}  // namespace

bool under_mpirun() {
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  return size && std::atoi(size) > 1;
}

int run_sweep_mpi(const protocols::Sweep& w, const std::string& out_dir, bool quiet, const std::string& self_exe) {
  MPI_Init(nullptr, nullptr);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const auto jobs = w.jobs();
  int rc = 0;
  if (rank == 0) {
    const auto pending = prepare_sweep_dir(w, out_dir);
    const int kept = static_cast<int>(jobs.size() - pending.size());
    if (!quiet)
      std::printf("sweep %s: %zu jobs, %d finished before; rank 0 hands them to %d ranks of 1 thread\n", w.file.c_str(),
                  jobs.size(), kept, size - 1);
    std::vector<int> job_of(size, -1);  // the job each rank runs
    std::vector<std::chrono::steady_clock::time_point> since(size);
    std::size_t next = 0;
    int stopped = 0, done = 0, failed = 0;
    while (stopped < size - 1) {
      int status = 0;
      MPI_Status st;
      MPI_Recv(&status, 1, MPI_INT, MPI_ANY_SOURCE, kAsk, MPI_COMM_WORLD, &st);
      const int from = st.MPI_SOURCE;
      if (job_of[from] >= 0) {
        const auto& j = jobs[static_cast<std::size_t>(job_of[from])];
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - since[from]).count();
        if (status == 0) {
          mark_job_done(j, out_dir, secs);
          ++done;
          write_campaign_outputs(w, out_dir, false);
        } else {
          ++failed;
          std::fprintf(stderr, "rig sweep: job %s failed on rank %d (status %d); its output is in %s/logs\n",
                       job_name(j).c_str(), from, status, out_dir.c_str());
        }
        if (!quiet)
          std::printf("sweep: %d of %zu jobs done, %d failed\n", kept + done, jobs.size(), failed);
      }
      int job = -1;
      if (next < pending.size()) job = static_cast<int>(pending[next++]);
      else ++stopped;
      job_of[from] = job;
      since[from] = std::chrono::steady_clock::now();
      MPI_Send(&job, 1, MPI_INT, from, kJob, MPI_COMM_WORLD);
    }
    const int finished = write_campaign_outputs(w, out_dir);
    if (!quiet)
      std::printf("sweep: %d of %zu jobs finished, %d failed; wrote %s/summary.csv\n", finished, jobs.size(), failed,
                  out_dir.c_str());
    rc = failed > 0 || finished < static_cast<int>(jobs.size()) ? 1 : 0;
  } else {
    int status = -1;
    for (;;) {
      MPI_Send(&status, 1, MPI_INT, 0, kAsk, MPI_COMM_WORLD);
      int job = -1;
      MPI_Recv(&job, 1, MPI_INT, 0, kJob, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (job < 0) break;
      const pid_t pid = start_job(w, jobs[static_cast<std::size_t>(job)], out_dir, self_exe);
      int ws = 0;
      waitpid(pid, &ws, 0);
      status = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
    }
  }
  MPI_Bcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
  MPI_Finalize();
  return rc;
}

void write_slurm_script(const protocols::Sweep& w, const std::string& out_dir, const std::string& self_exe) {
  namespace fs = std::filesystem;
  const auto pending = prepare_sweep_dir(w, out_dir);
  const fs::path out = fs::absolute(out_dir), script = out / "sweep.sbatch";
  if (pending.empty()) {
    std::printf("every job of %s has finished; nothing to submit (rig sweep %s --merge %s)\n", w.file.c_str(),
                w.file.c_str(), out_dir.c_str());
    return;
  }
  std::string tasks;
  for (std::size_t k : pending) tasks += (tasks.empty() ? "" : ",") + std::to_string(k);
  std::ofstream f(script);
  f << "#!/bin/bash\n"
    << "# " << pending.size() << " jobs of " << w.file << ", one array task each (task = job index)\n"
    << "#SBATCH --job-name=rig-sweep\n"
    << "#SBATCH --array=" << tasks << "\n"
    << "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --output=" << (out / "logs" / "slurm_%a.txt").string() << "\n"
    << "exec '" << self_exe << "' sweep '" << fs::absolute(w.file).string() << "' --out '" << out.string()
    << "' --task \"$SLURM_ARRAY_TASK_ID\"\n";
  f.close();
  if (!f) throw common::InputError(script.string() + ": cannot write the file");
  std::printf("wrote %s (%zu array tasks); submit it with\n  sbatch %s\nand merge what has finished with\n  rig sweep %s --merge %s\n",
              script.string().c_str(), pending.size(), script.string().c_str(), w.file.c_str(), out_dir.c_str());
}

int run_sweep_task(const protocols::Sweep& w, const std::string& out_dir, int k, const std::string& self_exe) {
  const auto jobs = w.jobs();
  if (k < 0 || k >= static_cast<int>(jobs.size()))
    throw common::InputError("--task " + std::to_string(k) + ": allowed 0 to " + std::to_string(jobs.size() - 1) + " (" +
                          std::to_string(jobs.size()) + " jobs)");
  const auto& j = jobs[static_cast<std::size_t>(k)];
  if (std::filesystem::exists(std::filesystem::path(out_dir) / "points" / job_name(j) / "job_done")) return 0;
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = start_job(w, j, out_dir, self_exe);
  int ws = 0;
  waitpid(pid, &ws, 0);
  const int status = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
  if (status == 0) mark_job_done(j, out_dir, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return status;
}

}  // namespace rig_app
