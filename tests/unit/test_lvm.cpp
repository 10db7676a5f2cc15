// LabVIEW Measurement Files and catman CSV: real LabVIEW files parse, and what
// we write reads back to the written precision.
#include <algorithm>
#include <sstream>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "lab_formats/lvm.hpp"

using namespace formats;
namespace fs = std::filesystem;

namespace {

std::string data(const std::string& f) { return std::string(RIG_TEST_DATA) + "/lvm/" + f; }

TEST(Lvm, ReadsADecimalCommaFileWithoutXColumns) {
  const formats::LvmFile f = formats::read_lvm(data("short.lvm"));
  EXPECT_EQ(f.decimal_separator, ',');
  ASSERT_EQ(f.segments.size(), 1u);
  const auto& s = f.segments[0];
  ASSERT_EQ(s.channels.size(), 2u);
  EXPECT_EQ(s.channels[0].name, "Excitation (Trigger)");
  EXPECT_EQ(s.channels[1].unit, "m/s^2");
  EXPECT_NEAR(s.channels[0].delta_x, 3.90625e-5, 1e-12);
  ASSERT_EQ(s.channels[0].y.size(), 10u);
  EXPECT_DOUBLE_EQ(s.channels[0].y[0], 0.914018);
  EXPECT_DOUBLE_EQ(s.channels[1].y[9], 1.212775);
}

TEST(Lvm, ReadsMultipleXColumnsAndAShortBlock) {
  const formats::LvmFile f = formats::read_lvm(data("multi_time_column.lvm"));
  const auto& s = f.segments.at(0);
  ASSERT_EQ(s.channels.size(), 2u);
  EXPECT_EQ(s.channels[1].name, "Acceleration");
  EXPECT_EQ(s.channels[1].unit, "g");
  ASSERT_EQ(s.channels[1].y.size(), 3u);  // Samples says 51200: only the rows present count
  EXPECT_DOUBLE_EQ(s.channels[1].x[2], 3.90625e-5);
  EXPECT_DOUBLE_EQ(s.channels[1].y[2], 0.467541);
}

TEST(Lvm, ReadsWriterVersion092WithoutDecimalSeparator) {
  const formats::LvmFile f = formats::read_lvm(data("no_decimal_separator.lvm"));
  EXPECT_EQ(f.header.at("Writer_Version"), "0.92");
  EXPECT_EQ(f.decimal_separator, '.');
  const auto& s = f.segments.at(0);
  ASSERT_EQ(s.channels.size(), 3u);
  EXPECT_EQ(s.channels[2].name, "az");
  EXPECT_DOUBLE_EQ(s.channels[2].y[3], -0.009433);
  EXPECT_DOUBLE_EQ(s.channels[0].x[3], 0.00075);
}

TEST(Lvm, ReadsCommentsAndEmptyFields) {
  const formats::LvmFile c = formats::read_lvm(data("with_comments.lvm"));
  ASSERT_EQ(c.segments.at(0).comments.size(), 9u);
  EXPECT_EQ(c.segments[0].comments[0], "LOST COMMUNICATION");
  EXPECT_EQ(c.segments[0].comments[1], "OK");
  EXPECT_DOUBLE_EQ(c.segments[0].channels[2].y[1], 89.8214);
  const formats::LvmFile e = formats::read_lvm(data("with_empty_fields.lvm"));
  const auto& s = e.segments.at(0);
  ASSERT_EQ(s.channels.size(), 7u);
  EXPECT_EQ(s.channels[6].name, "Dev0/Ai0 1");
  EXPECT_TRUE(std::isnan(s.channels[2].y[0]));
  EXPECT_DOUBLE_EQ(s.channels[6].y[1], -0.009206);
  EXPECT_DOUBLE_EQ(s.channels[0].x[2], 0.002);
}

TEST(Lvm, NumbersAreFormattedAsLabviewDoes) {
  EXPECT_EQ(formats::lvm_number(0.0, ','), "0,000000");
  EXPECT_EQ(formats::lvm_number(3.90625e-5, ','), "3,906250E-5");
  EXPECT_EQ(formats::lvm_number(0.00025, '.'), "0.000250");
  EXPECT_EQ(formats::lvm_number(-1.5, '.'), "-1.500000");
  EXPECT_EQ(formats::lvm_number(-2.5e-7, '.'), "-2.500000E-7");
}

formats::LvmTable sample_table() {
  formats::LvmTable t;
  t.names = {"Wall gauge 1", "Wall gauge 2", "Step"};
  t.units = {"kg", "kg", "-"};
  t.rate_hz = 2000.0;
  t.columns.resize(3);
  for (int k = 0; k < 4000; ++k) {
    t.columns[0].push_back(0.01 * std::sin(k * 0.01) + 1e-6 * k);
    t.columns[1].push_back(-3.3e-5 + 2e-9 * k);
    t.columns[2].push_back(k / 2000);
    t.comments.push_back(k % 2000 == 0 ? "step " + std::to_string(k / 2000) + ": pour starts" : "");
  }
  return t;
}

// The writers format through std::to_chars; the characters must be printf's,
// as the files were written before (LabVIEW's %.6f with its own exponent
// form below 1e-4, catman's %.9g), over magnitudes from 1e-12 to 1e6.
TEST(Lvm, FastFormattingGivesPrintfsCharacters) {
  auto reference = [](double v, char dec) {  // the printf formatting used before
    char buf[64];
    if (std::isnan(v)) return std::string("NaN");
    std::string s;
    if (v != 0.0 && std::fabs(v) < 1e-4) {
      int e = static_cast<int>(std::floor(std::log10(std::fabs(v))));
      double m = v / std::pow(10.0, e);
      std::snprintf(buf, sizeof buf, "%.6f", m);
      if (std::fabs(std::strtod(buf, nullptr)) >= 10.0) { ++e; m = v / std::pow(10.0, e); std::snprintf(buf, sizeof buf, "%.6f", m); }
      s = std::string(buf) + "E" + std::to_string(e);
    } else {
      std::snprintf(buf, sizeof buf, "%.6f", v);
      s = buf;
      if (s == "-0.000000") s = "0.000000";
    }
    for (char& c : s) if (c == '.') c = dec;
    return s;
  };
  std::uint64_t state = 12345;
  auto next = [&]() {  // SplitMix64, uniform in [0, 1)
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  std::vector<double> values = {0.0, -0.0, 1e-4, -1e-4, 9.9999995e-5, 0.0000005, -0.0000004999, 0.5e-6, 1.0, 2.5e-7};
  for (int k = 0; k < 20000; ++k) values.push_back((next() < 0.5 ? -1.0 : 1.0) * std::pow(10.0, -12.0 + 18.0 * next()));
  formats::LvmTable t;
  t.names = {"x"};
  t.units = {"kg"};
  t.columns = {values};
  t.rate_hz = 2000.0;
  const fs::path csv = fs::temp_directory_path() / ("rig_fmt_" + std::to_string(::getpid()) + ".csv");
  formats::write_catman_csv(csv.string(), t, formats::CsvOptions{});
  std::ifstream in(csv, std::ios::binary);
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  int mismatches = 0;
  for (std::size_t r = 0; r < values.size(); ++r) {
    for (char dec : {',', '.'})
      if (formats::lvm_number(values[r], dec) != reference(values[r], dec) && ++mismatches < 5)
        ADD_FAILURE() << values[r] << ": " << formats::lvm_number(values[r], dec) << " against printf's " << reference(values[r], dec);
    char expect[160], a[64], b[64];
    std::snprintf(a, sizeof a, "%.9g", r / 2000.0);
    std::snprintf(b, sizeof b, "%.9g", values[r]);
    std::snprintf(expect, sizeof expect, "%s;%s;\r", a, b);
    std::string e = expect;
    for (char& c : e) if (c == '.') c = ',';
    ASSERT_TRUE(std::getline(in, line));
    if (line != e && ++mismatches < 5) ADD_FAILURE() << "row " << r << ": " << line << " against printf's " << e;
  }
  EXPECT_EQ(mismatches, 0);
  fs::remove(csv);
}

TEST(Lvm, WriteThenReadIsLosslessToTheWrittenPrecision) {
  for (char dec : {',', '.'}) {
    const formats::LvmTable t = sample_table();
    formats::LvmWriteOptions o;
    o.decimal_separator = dec;
    const formats::LvmFile f = formats::parse_lvm(formats::format_lvm(t, o), "roundtrip.lvm");
    EXPECT_EQ(f.decimal_separator, dec);
    ASSERT_EQ(f.segments.size(), 1u);
    const auto& s = f.segments[0];
    ASSERT_EQ(s.channels.size(), 3u);
    EXPECT_EQ(s.channels[0].name, "Wall gauge 1");
    EXPECT_EQ(s.channels[0].unit, "kg");
    EXPECT_NEAR(s.channels[0].delta_x, 5e-4, 1e-15);
    for (std::size_t c = 0; c < 3; ++c)
      for (std::size_t k = 0; k < t.columns[c].size(); ++k) {
        const double v = t.columns[c][k];
        const double tol = std::fabs(v) < 1e-4 ? 5e-7 * std::fabs(v) : 5e-7 * 1.0000001;  // 6 decimals / 7 digits
        ASSERT_NEAR(s.channels[c].y[k], v, tol) << c << " " << k;
      }
    EXPECT_NEAR(s.channels[0].x[3999], 3999 / 2000.0, 5e-7);
    EXPECT_EQ(s.comments[2000], "step 1: pour starts");
    EXPECT_EQ(s.comments[2001], "");
  }
}

TEST(Lvm, CorruptFilesAreRefusedWithTheLine) {
  try {
    formats::parse_lvm("LabVIEW Measurement\t\nWriter_Version\t2\n***End_of_Header***\t\n\t\nChannels\t1\t\nX0\t0\t\n"
              "***End_of_Header***\t\t\nX_Value\ta\tComment\n0.0\t1.5\n0.1\t1,x\n",
              "bad.lvm");
    FAIL() << "accepted";
  } catch (const formats::LvmError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.lvm:10:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(formats::parse_lvm("not an lvm\n", "x.lvm"), formats::LvmError);
}

TEST(CatmanCsv, WriteThenReadRoundTrips) {
  const formats::LvmTable t = sample_table();
  const std::string path = (std::filesystem::temp_directory_path() / "rig_catman_test.csv").string();
  formats::write_catman_csv(path, t, formats::CsvOptions{});
  const formats::LvmTable r = formats::read_catman_csv(path);
  EXPECT_EQ(r.names, t.names);
  EXPECT_EQ(r.units, t.units);
  EXPECT_NEAR(r.rate_hz, 2000.0, 1e-6);
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < t.columns[c].size(); ++k)
      ASSERT_NEAR(r.columns[c][k], t.columns[c][k], 1e-8 * std::max(1e-3, std::fabs(t.columns[c][k])));
  EXPECT_EQ(r.comments[2000], "step 1: pour starts");
  std::filesystem::remove(path);
}

// Rows with and without a comment have the width the X_Value line declares:
// the common Python reader lvm_read builds one array of all rows and fails on
// rows of two widths ("inhomogeneous shape").
TEST(Lvm, EveryDataRowHasTheHeaderWidth) {
  const formats::LvmTable t = sample_table();
  const std::string text = formats::format_lvm(t, formats::LvmWriteOptions{});
  std::istringstream in(text);
  std::string line;
  std::size_t width = 0, rows = 0, commented = 0;
  bool data = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t fields = static_cast<std::size_t>(std::count(line.begin(), line.end(), '\t')) + 1;
    if (line.rfind("X_Value", 0) == 0) {
      width = fields;
      data = true;
      continue;
    }
    if (!data || line.empty()) continue;
    ++rows;
    if (line.back() != '\t') ++commented;
    ASSERT_EQ(fields, width) << "row " << rows << ": " << line;
  }
  EXPECT_EQ(width, 5u);  // X_Value, 3 channels, Comment
  EXPECT_EQ(rows, t.columns[0].size());
  EXPECT_GE(commented, 1u);
}

// A comment holding the separator, a quote and a decimal comma comes back as it was written.
TEST(CatmanCsv, ACommentWithTheSeparatorRoundTrips) {
  formats::LvmTable t = sample_table();
  const std::string note = "step 1: pour starts; 0,050 kg \"reference\"";
  t.comments[10] = note;
  const std::string path = (std::filesystem::temp_directory_path() / "rig_catman_sep_test.csv").string();
  formats::write_catman_csv(path, t, formats::CsvOptions{});
  const formats::LvmTable r = formats::read_catman_csv(path);
  ASSERT_EQ(r.comments.size(), t.columns[0].size());
  EXPECT_EQ(r.comments[10], note);
  EXPECT_EQ(r.comments[2000], "step 1: pour starts");
  EXPECT_EQ(r.names, t.names);
  EXPECT_NEAR(r.columns[1][10], t.columns[1][10], 1e-8 * std::max(1e-3, std::fabs(t.columns[1][10])));
  std::filesystem::remove(path);
}

}  // namespace

namespace {

// A continuously logged file: a second segment (its own channel header) after
// the first block; `Samples` describes each block only.
TEST(Lvm, ReadsSeveralSegments) {
  formats::LvmTable t;
  t.names = {"a"};
  t.units = {"kg"};
  t.columns = {{1.0, 2.0, 3.0}};
  formats::LvmWriteOptions o;
  o.decimal_separator = '.';
  std::string text = formats::format_lvm(t, o);
  const std::string header_end = "***End_of_Header***\t\r\n\t\r\n";
  const std::string second = text.substr(text.find(header_end) + header_end.size());  // channel header + data
  std::string again = second;
  again.replace(again.find("1.000000\t\r\n"), 11, "4.000000\t\r\n");
  text += again;
  const formats::LvmFile f = formats::parse_lvm(text, "segments.lvm");
  ASSERT_EQ(f.segments.size(), 2u);
  const auto all = f.column(0);
  ASSERT_EQ(all.size(), 6u);
  EXPECT_DOUBLE_EQ(all[0], 1.0);
  EXPECT_DOUBLE_EQ(all[3], 4.0);
  EXPECT_DOUBLE_EQ(all[5], 3.0);
}

}  // namespace
