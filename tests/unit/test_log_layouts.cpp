// Lab logs as the lab's software writes them in its several layouts, and as
// they arrive damaged: each catman CSV variant is read with every channel and
// every row, and what is cut, inconsistent or ambiguous is refused with the
// file, the line and the reason, never read as a missing value or a wrong row.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>
#include <algorithm>

#include <H5Cpp.h>

#include "lab_formats/lvm.hpp"
#include "sensors/step_analysis.hpp"

using namespace sensors;

namespace {

std::string refusal(const std::string& text, const std::string& name, const formats::CsvReadOptions& o = {}) {
  try {
    (void)formats::parse_catman_csv(text, name, o);
  } catch (const formats::LvmError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string lvm_refusal(const std::string& text, const std::string& name) {
  try {
    (void)formats::parse_lvm(text, name);
  } catch (const formats::LvmError& e) {
    return e.what();
  }
  return "(accepted)";
}

// catman's layouts: German/Finnish locale with units and a Comment column (the
// emulator's own), no Comment column, no units row, an English-locale export,
// a tab-separated one. Every channel and every data row comes back.
TEST(CatmanLayouts, EachVariantIsReadWhole) {
  struct Case {
    const char* what;
    std::string text;
    std::vector<std::string> units;
  };
  const std::vector<Case> cases = {
      {"German, units, Comment", "\"Time\";\"wall 1\";\"wall 2\";\"Comment\"\n\"s\";\"kg\";\"kg\";\"\"\n0;0,5;-1,25;tare\n0,0005;0,75;-1,5;\n0,001;1;2;\n",
       {"kg", "kg"}},
      {"no Comment column", "\"Time\";\"wall 1\";\"wall 2\"\n\"s\";\"kg\";\"kg\"\n0;0,5;-1,25\n0,0005;0,75;-1,5\n0,001;1;2\n", {"kg", "kg"}},
      {"no units row", "\"Time\";\"wall 1\";\"wall 2\";\"Comment\"\n0;0,5;-1,25;tare\n0,0005;0,75;-1,5;\n0,001;1;2;\n", {}},
      {"English locale", "\"Time\",\"wall 1\",\"wall 2\"\n\"s\",\"kg\",\"kg\"\n0,0.5,-1.25\n0.0005,0.75,-1.5\n0.001,1,2\n", {"kg", "kg"}},
      {"tab separated, CRLF", "Time\twall 1\twall 2\r\ns\tkg\tkg\r\n0\t0.5\t-1.25\r\n0.0005\t0.75\t-1.5\r\n0.001\t1\t2\r\n", {"kg", "kg"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const formats::LvmTable t = formats::parse_catman_csv(c.text, "variant.csv");
    ASSERT_EQ(t.names, (std::vector<std::string>{"wall 1", "wall 2"}));
    EXPECT_EQ(t.units, c.units);
    ASSERT_EQ(t.columns.size(), 2u);
    ASSERT_EQ(t.columns[0].size(), 3u);
    EXPECT_EQ(t.columns[0][0], 0.5);
    EXPECT_EQ(t.columns[1][0], -1.25);
    EXPECT_EQ(t.columns[1][2], 2.0);
    EXPECT_NEAR(t.rate_hz, 2000.0, 1e-9);
  }
  // Given separators override what the file suggests.
  formats::CsvReadOptions semicolon_point{';', '.'};
  const formats::LvmTable t = formats::parse_catman_csv("Time;a\ns;kg\n0;1.5\n0.5;2\n", "given.csv", semicolon_point);
  EXPECT_EQ(t.columns[0][1], 2.0);
  EXPECT_NEAR(t.rate_hz, 2.0, 1e-12);
}

// What cannot be read as it stands: the message names the file, the line and
// the cause.
TEST(CatmanLayouts, DamagedOrAmbiguousFilesAreRefusedWithLineAndReason) {
  const std::string head = "\"Time\";\"wall 1\";\"wall 2\";\"Comment\"\n\"s\";\"kg\";\"kg\";\"\"\n";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      // A German-locale file saved with ',' between fields: the decimal commas split the numbers.
      {"\"Time\",\"a\",\"b\"\n\"s\",\"kg\",\"kg\"\n0,0,5,1,5\n", {"bad.csv:3:", "decimal comma", "--separator"}},
      {head + "0;0,5;1;\n0,0005;0,5;1;\n0,001;0,", {"bad.csv:5:", "ends inside"}},
      {head + "0;0,5;1;\n0,0005;0,5;1;\n0,0025;0,5;1;\n", {"bad.csv:5:", "rows missing"}},
      {head + "0;0,5;1;\n\n0,0005;0,5;1;\n", {"bad.csv:4:", "blank line"}},
      {head + "0;0,5;;\n", {"bad.csv:3:", "no value", "wall 2"}},
      {head + "0;1.000,5;1;\n", {"bad.csv:3:", "--decimal"}},
      {head + "0;0,5;1;\n0;0,5;1;\n", {"bad.csv:4:", "does not increase"}},
      {"\"Time\"\n0\n", {"bad.csv:1:"}},
      {head, {"bad.csv:2:", "no data rows"}},
  };
  for (const auto& [text, parts] : cases) {
    const std::string m = refusal(text, "bad.csv");
    for (const std::string& p : parts) EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' not in: " << m;
  }
}

// An LVM whose last row is cut, and one whose header says '.' with numbers in
// ',': the line and the cause, not a NaN read on.
TEST(LvmDamage, CutRowsAndAMismatchedDecimalSeparatorNameTheLine) {
  formats::LvmTable t;
  t.names = {"wall gauge 1", "base gauge 1"};
  t.units = {"kg", "kg"};
  t.columns = {{0.5, 0.25, 0.125, 1.5}, {1.0, 2.0, 3.0, 4.0}};
  formats::LvmWriteOptions o;
  o.decimal_separator = '.';
  const std::string whole = formats::format_lvm(t, o);
  // Cut inside the last row's first channel: "0.001500\t1.5" (a cut inside
  // the last field leaves a shorter number, which no reader can tell).
  std::string cut = whole.substr(0, whole.rfind("\t1.500000") + 4);
  std::size_t lines = static_cast<std::size_t>(std::count(cut.begin(), cut.end(), '\n')) + 1;
  std::string m = lvm_refusal(cut, "cut.lvm");
  EXPECT_NE(m.find("cut.lvm:" + std::to_string(lines) + ":"), std::string::npos) << m;
  EXPECT_NE(m.find("ends inside"), std::string::npos) << m;
  // The header says '.', the rows use ','.
  std::string swapped = whole;
  const std::size_t data = swapped.find("X_Value");
  for (std::size_t i = swapped.find('\n', data); i < swapped.size(); ++i)
    if (swapped[i] == '.') swapped[i] = ',';
  const std::size_t first_row = static_cast<std::size_t>(std::count(whole.begin(), whole.begin() + data, '\n')) + 2;
  m = lvm_refusal(swapped, "swapped.lvm");
  EXPECT_NE(m.find("swapped.lvm:" + std::to_string(first_row) + ":"), std::string::npos) << m;
  EXPECT_NE(m.find("decimal separator is '.'"), std::string::npos) << m;
}

// An empty field inside a gauge channel (LabVIEW writes one for a missing
// value) is named with its line and time when the channel is used as a gauge.
TEST(LvmDamage, AMissingGaugeValueIsNamedWithItsLineAndTime) {
  formats::LvmTable t;
  t.names = {"wall gauge 1", "base gauge 1"};
  t.units = {"kg", "kg"};
  t.columns = {{0.5, 0.25, std::nan(""), 1.5}, {1.0, 2.0, 3.0, 4.0}};
  const std::string path = (std::filesystem::temp_directory_path() / ("rig_missing_" + std::to_string(::getpid()) + ".lvm")).string();
  formats::write_lvm(path, t, formats::LvmWriteOptions{});
  const formats::LvmFile f = formats::read_lvm(path);
  const std::size_t line = f.segments.at(0).first_data_line + 2;
  try {
    (void)read_load_record(path, ChannelRoles{});
    ADD_FAILURE() << "read";
  } catch (const formats::LvmError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("line " + std::to_string(line) + " (t = 0.0010 s)"), std::string::npos) << m;
    EXPECT_NE(m.find("'wall gauge 1' has no value"), std::string::npos) << m;
  }
  std::filesystem::remove(path);
}

// Every writer through every reader: an emulated run's acquisition.lvm (LVM
// reader), acquisition.csv (catman reader, layout found from the file) and
// run.h5 (HDF5) hold the same wall path, row for row, within the LVM's six
// decimals, with the same comments in both text files.
TEST(LabFiles, EveryWriterReadsBackThroughEveryReader) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_files_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ASSERT_EQ(std::system((std::string(RIG_BINARY) + " run " + RIG_TEST_DATA + "/experiments/tiny.yaml -q -j 1 --set protocol.steps=1 --out " +
                         dir.string() + " > /dev/null 2>&1")
                            .c_str()),
            0);
  const fs::path r = dir / "realization_1";
  const formats::LvmFile lvm = formats::read_lvm((r / "acquisition.lvm").string());
  const formats::LvmTable csv = formats::read_catman_csv((r / "acquisition.csv").string());
  const auto& seg = lvm.segments.at(0);
  std::size_t lw = 0, cw = 0;
  for (std::size_t c = 0; c < seg.channels.size(); ++c)
    if (seg.channels[c].name == "wall") lw = c;
  for (std::size_t c = 0; c < csv.names.size(); ++c)
    if (csv.names[c] == "wall") cw = c;
  ASSERT_EQ(seg.channels[lw].name, "wall");
  ASSERT_EQ(csv.names[cw], "wall");
  H5::H5File h5((r / "run.h5").string(), H5F_ACC_RDONLY);
  H5::DataSet ds = h5.openDataSet("observables/wall/lab/value");
  hsize_t n = 0;
  ds.getSpace().getSimpleExtentDims(&n);
  std::vector<double> h(n);
  ds.read(h.data(), H5::PredType::NATIVE_DOUBLE);
  const auto& y = seg.channels[lw].y;
  ASSERT_EQ(y.size(), csv.columns[cw].size());
  ASSERT_EQ(y.size(), h.size());
  ASSERT_GT(y.size(), 1000u);
  for (std::size_t i = 0; i < y.size(); ++i) {
    ASSERT_NEAR(y[i], h[i], 5.1e-7) << "row " << i;
    ASSERT_NEAR(csv.columns[cw][i], h[i], 1e-9 * std::max(1.0, std::fabs(h[i]))) << "row " << i;
  }
  ASSERT_EQ(seg.comments.size(), csv.comments.size());
  std::size_t marks = 0;
  for (std::size_t i = 0; i < seg.comments.size(); ++i) {
    ASSERT_EQ(seg.comments[i], csv.comments[i]) << "row " << i;
    marks += !seg.comments[i].empty();
  }
  EXPECT_GE(marks, 3u);  // the tare, the DEM start with the pour, the window and the end (some share a row)
  EXPECT_NEAR(csv.rate_hz, 2000.0, 1e-6);
  fs::remove_all(dir);
}

}  // namespace
