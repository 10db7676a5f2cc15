// The demo's documented numbers are the binary's: each preset run as the
// page holds it (`rig run PRESET -j1`, seed 1) gives the grains, h/d and wall
// forces of docs/demo.md's presets table (bench/demo/regenerate.py writes it),
// pours at least 98 % of every step's grains without a warning, and the
// README's quick start prints the lines the README shows.
#include <gtest/gtest.h>

#include "../command_support.hpp"
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) { return rigtest::file_text(p); }
std::string output(const std::string& args) { return rigtest::run_rig(args).text; }

// The cells of the table row of `preset` in docs/demo.md.
std::vector<std::string> table_row(const std::string& doc, const std::string& preset) {
  const std::size_t at = doc.find("| `" + preset + "` |");
  std::vector<std::string> cells;
  if (at == std::string::npos) return cells;
  std::stringstream line(doc.substr(at + 1, doc.find('\n', at) - at - 1));
  for (std::string c; std::getline(line, c, '|');) {
    const std::size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
    cells.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
  }
  return cells;
}

TEST(DemoDocs, TheTableIsWhatTheBinaryPrints) {
  const std::string doc = slurp(fs::path(RIG_SOURCE_DIR) / "docs" / "demo.md");
  const fs::path dir = fs::temp_directory_path() / ("rig_demo_docs_" + std::to_string(getpid()));
  for (const std::string preset : {"high_pour", "low_pour", "radial_release"}) {
    SCOPED_TRACE(preset);
    const std::string out = output("run " + std::string(RIG_SOURCE_DIR) + "/examples/demo/" + preset + ".yaml -j1 --force --out " +
                                   (dir / preset).string());
    EXPECT_EQ(out.find("grains poured"), std::string::npos) << out;  // the preset pours its mass
    // steps.csv as the regenerating script reads it.
    std::ifstream f(dir / preset / "steps.csv");
    std::string header, line, grains, hd, walls;
    std::getline(f, header);
    for (int k = 0; std::getline(f, line); ++k) {
      std::vector<std::string> c;
      std::stringstream ss(line);
      for (std::string v; std::getline(ss, v, ',');) c.push_back(v);
      ASSERT_GE(c.size(), 12u);
      char buf[96];
      grains += (k ? ", " : "") + c[11];
      std::snprintf(buf, sizeof buf, "%s%.1f", k ? ", " : "", std::stod(c[4]));
      hd += buf;
      std::snprintf(buf, sizeof buf, "%s%+.3f (%+.3f)", k ? ", " : "", std::stod(c[9]) / std::stod(c[2]), std::stod(c[7]));
      walls += buf;
    }
    const auto row = table_row(doc, preset);
    ASSERT_EQ(row.size(), 6u) << "docs/demo.md has no presets table row for " << preset;
    EXPECT_EQ(row[3], grains) << "rerun bench/demo/regenerate.py";
    EXPECT_EQ(row[4], hd) << "rerun bench/demo/regenerate.py";
    EXPECT_EQ(row[5], walls) << "rerun bench/demo/regenerate.py";
    if (preset == "high_pour") {
      // The README's quick start shows these lines.
      const std::string readme = slurp(fs::path(RIG_SOURCE_DIR) / "README.md");
      std::stringstream lines(out);
      int shown = 0;
      for (std::string l; std::getline(lines, l);)
        if (l.find("realization 1 step") != std::string::npos) {
          EXPECT_NE(readme.find(l), std::string::npos) << "the README's quick start lacks: " << l;
          ++shown;
        }
      EXPECT_EQ(shown, 2);
    }
  }
  fs::remove_all(dir);
}

}  // namespace
