#include "formats/acquisition_files.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

#include "common/units.hpp"
#include "lab_formats/lvm.hpp"

namespace formats {

namespace {

using rig::AcquisitionResult;
using rig::AcquisitionSpec;

// Per step, the rows [start, end) of its pour to its end.
std::vector<std::pair<std::size_t, std::size_t>> step_rows(const AcquisitionResult& result) {
  std::vector<std::pair<std::size_t, std::size_t>> rows;
  for (const rig::StepSummary& s : result.steps)
    rows.emplace_back(result.sample_of(s.window.start), result.sample_of(s.window.end));
  return rows;
}

// The channels (each gauge and the path's sum per load path, then the step
// index) and the comments of the marked rows.
LvmColumns columns_of(const AcquisitionSpec& spec, const AcquisitionResult& result) {
  const std::size_t rows = result.rows;
  std::map<std::size_t, std::string> comments;
  auto mark = [&](std::size_t i, const std::string& text) {
    if (i >= rows) return;
    std::string& c = comments[i];
    c = c.empty() ? text : c + "; " + text;
  };
  char buf[160];
  std::snprintf(buf, sizeof buf, "record starts unloaded; channels tared over the first %g s", spec.tare);
  mark(0, buf);
  mark(result.sample_of(0.0), "DEM starts");
  for (const rig::StepSummary& s : result.steps) {
    mark(result.sample_of(s.window.start), "step " + std::to_string(s.index) + ": pour starts");
    std::snprintf(buf, sizeof buf, "step %d: averaging window (%g s) starts", s.index, s.window.end - s.window.average_from);
    mark(result.sample_of(s.window.average_from), buf);
    mark(result.sample_of(s.window.end) - 1, "step " + std::to_string(s.index) + ": ends");
  }
  LvmColumns t;
  t.rate_hz = spec.sample_rate;
  for (const rig::PathChannels& r : result.paths) {
    for (std::size_t g = 0; g < r.gauges.size(); ++g) {
      t.names.push_back(rows == 0 ? r.name : r.name + " gauge " + std::to_string(g + 1));
      t.units.push_back("kg");
    }
    t.names.push_back(r.name);
    t.units.push_back("kg");
  }
  if (!result.steps.empty()) {
    t.names.push_back("step");
    t.units.push_back("-");
  }
  t.comments = std::move(comments);
  return t;
}

// The record's start, as LabVIEW stamps it (local time): the realization's
// start, or now if it is not set.
LvmWriteOptions stamp_of(const AcquisitionSpec& spec, const AcquisitionResult& result) {
  LvmWriteOptions lo;
  lo.decimal_separator = spec.decimal_separator;
  const std::time_t now = result.start_time > 0 ? static_cast<std::time_t>(result.start_time) : std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char tb[64];
  std::strftime(tb, sizeof tb, "%Y/%m/%d", &tm);
  lo.date = tb;
  std::strftime(tb, sizeof tb, "%H:%M:%S", &tm);
  lo.time = std::string(tb) + spec.decimal_separator + "000000";
  return lo;
}

[[noreturn]] void cannot_write(const std::string& path) {
  throw std::runtime_error("cannot write " + path + " (" + std::strerror(errno) + ")");
}

// truth.csv's rows of a block: time, then per path N and kg (printf's "%.6f"
// and ",%.9e" through std::to_chars: the same characters, faster).
void truth_rows(const std::vector<rig::PathRecord>& block, std::size_t b0, double rate, std::string& text) {
  text.clear();
  const std::size_t m = block[0].truth_n.size();
  char num[64];
  for (std::size_t i = 0; i < m; ++i) {
    text.append(num, std::to_chars(num, num + sizeof num, (b0 + i) / rate, std::chars_format::fixed, 6).ptr);
    for (const rig::PathRecord& r : block) {
      for (double v : {r.truth_n[i], r.truth_n[i] / common::kGravity}) {
        text += ',';
        text.append(num, std::to_chars(num, num + sizeof num, v, std::chars_format::scientific, 9).ptr);
      }
    }
    text += '\n';
  }
}

}  // namespace

void write_acquisition_files(const std::string& dir, const AcquisitionSpec& spec, const AcquisitionResult& result) {
  const std::vector<std::pair<std::size_t, std::size_t>> steps = step_rows(result);
  const LvmColumns t = columns_of(spec, result);
  const LvmWriteOptions lo = stamp_of(spec, result);
  CsvOptions co;
  co.separator = spec.csv_separator;
  co.decimal_separator = spec.decimal_separator;
  RecordWriter lvm(RecordWriter::Format::Lvm, dir + "/acquisition.lvm", nullptr, t, result.rows, lo, co);
  RecordWriter csv(RecordWriter::Format::CatmanCsv, dir + "/acquisition.csv", nullptr, t, result.rows, lo, co);
  const std::string truth_path = dir + "/truth.csv";
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> truth_file(std::fopen(truth_path.c_str(), "w"), std::fclose);
  std::FILE* f = truth_file.get();
  if (!f) cannot_write(truth_path);
  std::fprintf(f, "time");
  for (const rig::PathChannels& r : result.paths) std::fprintf(f, ",%s_N,%s_kg", r.name.c_str(), r.name.c_str());
  std::fprintf(f, "\n");
  // One pass over the record feeds all three files.
  rig::RecordReader reader(result);
  std::vector<rig::PathRecord> block;
  std::vector<double> step_channel;
  std::vector<std::span<const double>> columns;
  std::string text;
  while (reader.next(block)) {
    const std::size_t b0 = reader.first_row(), m = block[0].truth_n.size();
    columns.clear();
    for (const rig::PathRecord& r : block) {
      for (const sensors::GaugeRecord& g : r.gauges) columns.emplace_back(g.value);
      columns.emplace_back(r.value_kg);
    }
    if (!result.steps.empty()) {
      step_channel.assign(m, 0.0);
      for (std::size_t s = 0; s < steps.size(); ++s)
        for (std::size_t i = std::max(steps[s].first, b0); i < std::min(steps[s].second, b0 + m); ++i)
          step_channel[i - b0] = result.steps[s].index;
      columns.emplace_back(step_channel);
    }
    lvm.append(columns);
    csv.append(columns);
    truth_rows(block, b0, spec.sample_rate, text);
    if (std::fwrite(text.data(), 1, text.size(), f) != text.size()) cannot_write(truth_path);
  }
  lvm.close();
  csv.close();
  if (std::fclose(truth_file.release()) != 0) cannot_write(truth_path);
}

}  // namespace formats
