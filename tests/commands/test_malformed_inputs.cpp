// Replays the committed corpus of malformed inputs (tests/data/malformed/,
// made by scripts/make_malformed_corpus.py, plus whatever scripts/fuzz found)
// through the same entry points the fuzzers use: every file is parsed or
// refused with the parser's input error; none crashes, hangs or raises
// anything else (the sanitizer build in CI checks the memory side). Files
// whose name says what is wrong with them must be refused, with a message.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/wait.h>

#include "tests/fuzz/fuzz_entry.hpp"

namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Variants that are valid input in another spelling may parse: other line
// endings, UTF-16 with a byte-order mark (YAML allows it), NaN cells (LabVIEW
// writes NaN for a missing value), a repeated key, rows of other lengths.
const std::set<std::string> kMayParse = {"crlf", "utf16", "duplicate_key", "decimal_point_mismatch", "ragged_rows", "nan_cell"};

void replay(const std::string& kind) {
  const fs::path dir = fs::path(RIG_TEST_DATA) / "malformed" / kind;
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_directory()) continue;  // the "file that is a directory": see the CLI test
    ++files;
    const std::string stem = entry.path().stem().string();
    std::string message;
    const auto t0 = std::chrono::steady_clock::now();
    const rigfuzz::Outcome o = rigfuzz::feed(kind, bytes_of(entry.path()), &message);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NE(o, rigfuzz::Outcome::Defect) << entry.path() << ": " << message;
    EXPECT_LT(seconds, 5.0) << entry.path() << " took " << seconds << " s";
    if (!kMayParse.count(stem) && stem.rfind("crash-", 0) != 0) {
      EXPECT_EQ(o, rigfuzz::Outcome::Refused) << entry.path() << " was accepted";
      EXPECT_NE(message.find("fuzz." + kind), std::string::npos) << entry.path() << ": the message names no file: " << message;
    }
  }
  EXPECT_GE(files, kind == "csv" ? 10 : 15);
}

TEST(MalformedInputs, ExperimentFiles) { replay("experiment"); }
TEST(MalformedInputs, SceneFiles) { replay("scene"); }
TEST(MalformedInputs, LabViewLogs) { replay("lvm"); }
TEST(MalformedInputs, CatmanCsvLogs) { replay("csv"); }

// A log that is a directory is refused by the file readers, naming it.
TEST(MalformedInputs, LogThatIsADirectory) {
  const fs::path m = fs::path(RIG_TEST_DATA) / "malformed";
  for (const fs::path& d : {m / "lvm" / "a_directory.lvm", m / "csv" / "a_directory.csv"}) {
    try {
      if (d.extension() == ".lvm") (void)formats::read_lvm(d.string());
      else (void)formats::read_catman_csv(d.string());
      ADD_FAILURE() << d << " was read";
    } catch (const formats::LvmError& e) {
      EXPECT_NE(std::string(e.what()).find(d.filename().string()), std::string::npos) << e.what();
    }
  }
}

// Through the command line: a file that is a directory, an absent file and a
// corrupt file each end with a message naming the file and exit code 2.
TEST(MalformedInputs, CommandLineRefusesWithTheFileName) {
  const fs::path m = fs::path(RIG_TEST_DATA) / "malformed";
  const fs::path out = fs::temp_directory_path() / ("rig_malformed_" + std::to_string(::getpid()) + ".txt");
  for (const fs::path& f : {m / "experiment" / "a_directory.yaml", m / "experiment" / "absent.yaml",
                            m / "experiment" / "binary_junk.yaml", m / "scene" / "zero_radius.yaml",
                            m / "experiment" / "timestep_above_bound.yaml"}) {
    const int rc = std::system((std::string(RIG_BINARY) + " validate '" + f.string() + "' > " + out.string() + " 2>&1").c_str());
    const std::string msg = bytes_of(out);
    EXPECT_EQ(WEXITSTATUS(rc), 2) << f << ": " << msg;
    EXPECT_NE(msg.find(f.filename().string()), std::string::npos) << f << ": " << msg;
  }
  fs::remove(out);
}

}  // namespace
