// The command line's conventions: --version, a mistyped command named with
// the nearest one, `rig help`, exit code 2 for every command-line error,
// bounds said plainly, and `rig validate`'s output usable as a file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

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
}

// A --set error names the argument, not a line of the file it overrides; an
// empty value is refused rather than read as "the default".
TEST(CommandLine, SetErrorsNameTheArgument) {
  const Outcome bad = rig("validate --set protocol.steps=abc");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--set protocol.steps=abc: protocol.steps:"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.err.find(":1:1"), std::string::npos) << bad.err;
  const Outcome empty = rig("validate --set protocol.steps=");
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find("no value (protocol.steps=~ restores the default)"), std::string::npos) << empty.err;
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
