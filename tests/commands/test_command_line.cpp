// The command line's conventions: --version, a mistyped command named with
// the nearest one, `rig help`, exit code 2 for every command-line error,
// bounds said plainly, and `rig validate`'s output usable as a file.
#include <gtest/gtest.h>
#include <csignal>
#include <cstdio>

#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include "lab_formats/lvm.hpp"

namespace {

namespace fs = std::filesystem;

struct Outcome {
  int code;
  std::string out, err;
};

Outcome rig(const std::string& args) {
  const fs::path dir = fs::temp_directory_path();
  const std::string o = (dir / ("rig_cli_out_" + std::to_string(::getpid()))).string(),
                    e = (dir / ("rig_cli_err_" + std::to_string(::getpid()))).string();
  const int rc = std::system((std::string(RIG_BINARY) + " " + args + " > " + o + " 2> " + e).c_str());
  auto text = [](const std::string& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  Outcome r{WEXITSTATUS(rc), text(o), text(e)};
  fs::remove(o);
  fs::remove(e);
  return r;
}

TEST(CommandLine, FollowsTheUsualConventions) {
  Outcome v = rig("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("rig ", 0), 0u) << v.out;
  for (const auto& [typo, meant] : {std::pair{"rn", "run"}, {"valdate", "validate"}, {"swep", "sweep"}}) {
    const Outcome t = rig(typo);
    EXPECT_EQ(t.code, 2) << typo;
    EXPECT_NE(t.err.find(std::string("did you mean '") + meant + "'"), std::string::npos) << t.err;
  }
  const Outcome h = rig("help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("validate"), std::string::npos);
  const Outcome hr = rig("help run");  // a command's own options
  EXPECT_EQ(hr.code, 0);
  EXPECT_NE(hr.out.find("--resume"), std::string::npos) << hr.out;
  EXPECT_EQ(rig("help rn").code, 2);
  // CLI11's own errors (a missing argument, a bad value) exit with 2 too,
  // and a bound reads as a bound, not as the largest double in full.
  EXPECT_EQ(rig("sweep").code, 2);
  const Outcome t = rig("run --threads -2");
  EXPECT_EQ(t.code, 2);
  EXPECT_NE(t.err.find("0 to 1024"), std::string::npos) << t.err;
  const Outcome m = rig("calibrate x.lvm --step-mass -1");
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.err.find("must be above 0, not -1"), std::string::npos) << m.err;
  EXPECT_LT(m.err.size(), 200u) << m.err;
  // In the style of every other refusal, naming the command whose help says more.
  EXPECT_EQ(m.err.rfind("rig: error: ", 0), 0u) << m.err;
  const Outcome u = rig("run --nosuch");
  EXPECT_EQ(u.code, 2);
  EXPECT_EQ(u.err.rfind("rig: error: ", 0), 0u) << u.err;
  EXPECT_NE(u.err.find("--nosuch"), std::string::npos) << u.err;
  EXPECT_NE(u.err.find("rig run --help"), std::string::npos) << u.err;
}

// A --set error names the argument, not a line of the file it overrides; an
// empty value is refused rather than read as "the default".
TEST(CommandLine, SetErrorsNameTheArgumentNotTheFile) {
  const std::string demo = std::string(RIG_SOURCE_DIR) + "/examples/demo/high_pour.yaml";
  struct Case { const char* set; const char* says; };
  for (const Case c : {Case{"nosuch.key=1", "--set nosuch.key=1: nosuch: unknown key"},
                       Case{"scene.duration=1", "--set scene.duration=1: scene: unknown key"},
                       Case{"particles.diameter=0.03", "--set particles.diameter=0.03: hopper.release_radius ("},
                       Case{"protocol.waiting_time=1e-9", "--set protocol.waiting_time=1e-9: protocol.averaging_window ("}}) {
    const Outcome o = rig("validate " + demo + " --set " + c.set);
    EXPECT_EQ(o.code, 2) << c.set;
    EXPECT_NE(o.err.find(std::string("rig: error: ") + c.says), std::string::npos) << o.err;
  }
}

TEST(CommandLine, SetErrorsNameTheArgument) {
  const Outcome bad = rig("validate --set protocol.steps=abc");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--set protocol.steps=abc: protocol.steps:"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.err.find(":1:1"), std::string::npos) << bad.err;
  const Outcome empty = rig("validate --set protocol.steps=");
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find("no value (protocol.steps=~ restores the default)"), std::string::npos) << empty.err;
}

// Experiment files that are not what they seem: a tab in the indentation, a
// Latin-1 byte, a file of many megabytes, a directory, a material that is not
// defined, and a diameter in millimetres. Each is named with the file (and the
// line), and exits with 2; the millimetre slip validates with a warning.
TEST(CommandLine, ExperimentFilesThatAreNotWhatTheySeem) {
  const fs::path dir = fs::temp_directory_path() / ("rig_cli_files_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "tab.yaml") << "experiment:\n\tname: x\n";
  std::ofstream(dir / "latin1.yaml") << "experiment: {name: caf\xe9}\n";
  {
    std::ofstream big(dir / "big.yaml");
    for (int i = 0; i < 600000; ++i) big << "- 1234567\n";
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"validate " + (dir / "tab.yaml").string(), "tab.yaml:2:1: a tab in the indentation"},
      {"validate " + (dir / "latin1.yaml").string(), "latin1.yaml:1:23: a byte that is not UTF-8"},
      {"validate " + (dir / "big.yaml").string(), "an input file is at most 4 MB"},
      {"validate " + dir.string(), "is a directory, not a YAML file"},
      {"validate --set particles.material=gold", "the materials section defines: glass, steel, pmma"},
  };
  for (const auto& [args, needle] : cases) {
    const Outcome o = rig(args);
    EXPECT_EQ(o.code, 2) << args << ": " << o.err;
    EXPECT_NE(o.err.find(needle), std::string::npos) << args << ": " << o.err;
  }
  const Outcome mm = rig("validate --set tube.diameter=52 --set protocol.step_mass=0.05");
  EXPECT_EQ(mm.code, 0) << mm.err;
  EXPECT_NE(mm.err.find("millimetres by mistake?"), std::string::npos) << mm.err;
  fs::remove_all(dir);
}

// One run writes into an output directory at a time (a second, forced one
// is refused while the first runs), and a forced run replaces what an
// earlier run left: no realization_2 of a two-realization run survives a
// one-realization rerun.
TEST(CommandLine, OneRunPerOutputDirectoryAndForceReplacesItAll) {
  const fs::path dir = fs::temp_directory_path() / ("rig_cli_lock_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string tiny = std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml -q -j 1 --set protocol.steps=1 --out " + dir.string();
  ASSERT_EQ(rig("run " + tiny + " --set realizations=2").code, 0);
  ASSERT_TRUE(fs::exists(dir / "realization_2"));
  const std::string first = std::string(RIG_BINARY) + " run " + tiny + " --force > /dev/null 2>&1 &";
  ASSERT_EQ(std::system(first.c_str()), 0);
  // Once it holds the lock (a probe of our own fails to take it), a second
  // forced run into the same directory is refused.
  auto held = [&] {
    const int fd = ::open((dir / ".rig.lock").c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) return false;
    const bool busy = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
    ::close(fd);
    return busy;
  };
  bool locked = false;
  for (int k = 0; k < 200 && !(locked = held()); ++k) ::usleep(20000);
  ASSERT_TRUE(locked) << "the first run never took the lock";
  const Outcome second = rig("run " + tiny + " --force");
  EXPECT_EQ(second.code, 2) << second.err;
  EXPECT_NE(second.err.find("another rig run is writing into it"), std::string::npos) << second.err;
  // The first run's end: its own outputs and nothing of the earlier run's.
  for (int k = 0; k < 600 && held(); ++k) ::usleep(50000);
  EXPECT_FALSE(fs::exists(dir / "realization_2"));
  EXPECT_TRUE(fs::exists(dir / "realization_1"));
  fs::remove_all(dir);
}

// A file-system error says its cause: a full device ("No space left on
// device", from /dev/full) for a log the writers stream, an empty --out.
TEST(CommandLine, FileSystemErrorsSayTheirCause) {
  formats::LvmTable t;
  t.names = {"wall gauge 1"};
  t.units = {"kg"};
  t.columns = {std::vector<double>(200000, 0.5)};
  try {
    formats::write_lvm("/dev/full", t, formats::LvmWriteOptions{});
    ADD_FAILURE() << "a write to /dev/full succeeded";
  } catch (const formats::LvmError& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  const Outcome empty = rig("run " + std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml --out ''");
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find("--out: an empty directory name"), std::string::npos) << empty.err;
}

// On a terminal the progress line fits its width (it updates in place
// instead of wrapping) and leads with the time to go: run under a 70-column
// pseudo-terminal (util-linux `script`), every line between carriage returns
// is at most 69 characters.
TEST(CommandLine, ProgressFitsTheTerminal) {
  // util-linux's `script` (Debian's essential bsdutils) makes the terminal.
  ASSERT_EQ(std::system("command -v script > /dev/null 2>&1"), 0) << "no `script` to make a pseudo-terminal";
  const fs::path dir = fs::temp_directory_path() / ("rig_cli_tty_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cmd = "script -q -c \"stty cols 70; " + std::string(RIG_BINARY) + " run " + RIG_TEST_DATA +
                          "/experiments/tiny.yaml -j 1 --set protocol.steps=1 --out " + (dir / "out").string() + "\" " +
                          (dir / "typescript").string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream f(dir / "typescript");
  std::stringstream ss;
  ss << f.rdbuf();
  std::string text = ss.str();
  for (char& c : text)
    if (c == '\r') c = '\n';
  std::stringstream lines(text);
  int progress = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("realization 1/1, step", 0) != 0) continue;
    ++progress;
    EXPECT_LE(line.size(), 69u) << line;
    // A narrow terminal keeps the step, the time spent and the time to go.
    EXPECT_NE(line.find("to go"), std::string::npos) << line;
    EXPECT_NE(line.find("elapsed"), std::string::npos) << line;
  }
  EXPECT_GT(progress, 0) << text.substr(0, 2000);
  fs::remove_all(dir);
}

// Settings that are allowed but risky are named before anything runs: a
// stiff material whose time step makes the run hundreds of times the
// reference's (its expected time said), and a flux no hopper of that outlet
// delivers. The shipped demo presets raise neither.
TEST(CommandLine, RiskySettingsAreNamed) {
  const Outcome stiff = rig("validate --set materials.glass.youngs_modulus=1e15");
  EXPECT_EQ(stiff.code, 0) << stiff.err;
  EXPECT_NE(stiff.err.find("times the reference's"), std::string::npos) << stiff.err;
  EXPECT_NE(stiff.err.find("CPU-hours"), std::string::npos) << stiff.err;
  const std::string demo = std::string(RIG_SOURCE_DIR) + "/examples/demo/high_pour.yaml";
  const Outcome flux = rig("validate " + demo + " --set protocol.flux=100");
  EXPECT_NE(flux.err.find("protocol.flux: 100 kg/s is more than the hopper can deliver"), std::string::npos) << flux.err;
  for (const char* preset : {"high_pour", "low_pour", "radial_release"}) {
    const Outcome o = rig("validate " + std::string(RIG_SOURCE_DIR) + "/examples/demo/" + preset + ".yaml");
    EXPECT_EQ(o.err.find("warning"), std::string::npos) << preset << ": " << o.err;
  }
  EXPECT_EQ(rig("validate").err.find("warning"), std::string::npos);
}

// Off a terminal the first progress line comes at once (then one a minute),
// with a time to go from the cost model ("estimating") before the run's own
// pace is known; Ctrl-C inside the first step stops with exit 130 and the
// command that resumes it.
TEST(CommandLine, AnEarlyInterruptSaysHowToResume) {
  const fs::path dir = fs::temp_directory_path() / ("rig_cli_intr_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    freopen((dir / "out.txt").c_str(), "w", stdout);
    dup2(fileno(stdout), 2);
    const std::string out = (dir / "run").string();
    execl(RIG_BINARY, RIG_BINARY, "run", "-j", "1", "--out", out.c_str(), static_cast<char*>(nullptr));  // the reference: a long first step
    _exit(127);
  }
  // Interrupted once it runs (its first progress line written), inside the first step.
  for (int i = 0; i < 600; ++i) {
    std::ifstream g(dir / "out.txt");
    std::stringstream t;
    t << g.rdbuf();
    if (t.str().find("realization 1/1, step 1/10") != std::string::npos) break;
    usleep(100000);
  }
  usleep(300000);
  kill(pid, SIGINT);
  int st = 0;
  waitpid(pid, &st, 0);
  std::ifstream f(dir / "out.txt");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130) << text;
  EXPECT_NE(text.find("realization 1/1, step 1/10"), std::string::npos) << text;
  EXPECT_NE(text.find("to go (estimating)"), std::string::npos) << text;
  EXPECT_NE(text.find("Continue with: rig run --resume " + (dir / "run").string()), std::string::npos) << text;
  fs::remove_all(dir);
}

// A run's figures are drawn without matplotlib's warnings reaching the user,
// and each has data (coloured pixels of its lines).
TEST(CommandLine, FiguresAreDrawnQuietlyWithData) {
  const fs::path dir = fs::temp_directory_path() / ("rig_cli_figs_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Outcome r = rig("run " + std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml -q -j 1 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("Warning"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("No artists"), std::string::npos) << r.err;
  const std::string coloured = "/usr/bin/python3 -c \"import sys, matplotlib.image as m, numpy as n; a = m.imread(sys.argv[1]); "
                               "sys.exit(0 if (n.abs(a[..., 0] - a[..., 2]) > 0.2).sum() > 200 else 1)\" ";
  for (const char* png : {"fig1b_trace.png", "fig1c_wall_force.png", "fig6_layers.png"})
    EXPECT_EQ(std::system((coloured + (dir / png).string()).c_str()), 0) << png << " has no data";
  fs::remove_all(dir);
}

// A sweep keeps the base experiment it started with (DIR/base_experiment.yaml,
// which its jobs run): an edit of the file's values since is refused when the
// sweep is resumed, naming both; an edit of its comments is not a change.
TEST(CommandLine, ASweepKeepsItsBaseExperiment) {
  const fs::path dir = fs::temp_directory_path() / ("rig_cli_sweep_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml", dir / "base.yaml");
  std::ofstream(dir / "sweep.yaml") << "sweep:\n  experiment: base.yaml\n  axes:\n    - {key: protocol.steps, values: [1, 2]}\n";
  const std::string cmd = "sweep " + (dir / "sweep.yaml").string() + " --slurm " + (dir / "out").string();
  ASSERT_EQ(rig(cmd).code, 0);
  EXPECT_TRUE(fs::exists(dir / "out" / "base_experiment.yaml"));
  std::ofstream(dir / "base.yaml", std::ios::app) << "# a comment added later\n";
  EXPECT_EQ(rig(cmd).code, 0);
  std::ofstream(dir / "base.yaml", std::ios::app) << "numerics: {max_overlap: 0.05}\n";
  const Outcome changed = rig(cmd);
  EXPECT_EQ(changed.code, 2);
  EXPECT_NE(changed.err.find("the experiment changed since the sweep"), std::string::npos) << changed.err;
  fs::remove_all(dir);
}

// `rig validate > y.yaml` writes an experiment file that validates again; the
// verdict "ok" goes to stderr.
TEST(CommandLine, ValidateOutputIsAnExperimentFile) {
  const Outcome v = rig("validate " + std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_EQ(v.err.find("ok"), 0u) << v.err;
  EXPECT_EQ(v.out.find("\nok"), std::string::npos);
  const fs::path y = fs::temp_directory_path() / ("rig_cli_resolved_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(y) << v.out;
  const Outcome again = rig("validate " + y.string());
  EXPECT_EQ(again.code, 0) << again.err;
  fs::remove(y);
}

}  // namespace
