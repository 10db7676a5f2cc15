// The lab's processing of a stepwise-filling record, applied alike to real
// strain-gauge logs and to emulated ones: combine the two gauges of each load
// path, find every filling step (from the pour transients, or at given
// times), check the waiting windows, and take each step's mean over the end
// of its window. Knows samples and kilograms, not grains.
#pragma once
#include <string>
#include <vector>

#include "lab_formats/lvm.hpp"

namespace sensors {

// Which channels of a log make up each load path (0-based data columns) and
// how to turn them into kg mass-force: value = scale * (sum of the channels) - tare.
struct ChannelRoles {
  std::vector<int> wall, base;
  // kg per unit of the channels. Left at 1, the unit in the file's header
  // decides: kg (or none) as is, g / 1000, N (Newton, Newtons) / g.
  double scale = 1.0;
  double tare_seconds = 0.0; // >0: subtract the mean of the first tare_seconds (else: the log is tared)
  formats::CsvReadOptions csv;        // a catman CSV's separators (0: found from the file)
};

// A load record: both paths in kg, at `rate` Hz, from t = 0 at the first sample.
struct LoadRecord {
  std::string source;
  double rate = 0.0;
  std::vector<double> wall, base;
  // [start, end) of each step, s, from a channel named "step" that holds the
  // step's index inside it and 0 outside (the emulator's logs carry one; a
  // lab's acquisition may mark its pours the same way). Empty without one.
  std::vector<std::pair<double, double>> marked_steps;
};

// Every data channel of an LVM file or a catman CSV file (by extension).
struct LogChannels {
  std::vector<std::string> names, units;
  std::vector<std::vector<double>> columns;
  double rate = 0.0;
  std::vector<std::pair<std::size_t, std::size_t>> line_of_row;  // (first row, its file line) per block of consecutive lines
  // "line L (t = T s)" of a row, for messages.
  std::string where(std::size_t row) const;
};
LogChannels read_log_channels(const std::string& path, const formats::CsvReadOptions& csv = {});
// Throws LvmError naming the file, the line, the time and the channel when a
// channel in `cols` holds an empty or non-finite value (a cut or damaged log).
void require_values(const LogChannels& ch, const std::vector<int>& cols, const std::string& path);

// Roles from the channel names: names containing "wall" (or "tube") and
// "gauge" are the wall gauges, "base" and "gauge" the base gauges; throws
// LvmError naming the file and its channels when that finds none.
ChannelRoles roles_from_names(const std::vector<std::string>& names, const std::string& source);
// The record of an LVM file or a catman CSV file (by extension), with the
// given roles (or roles from the channel names when both lists are empty).
// kg per unit of a channel: `scale` when given (not 1), else from the file's
// unit (kg, g, N; none: kg); an unknown unit is refused, naming the channel.
double kg_per_unit(const std::string& unit, double scale, const std::string& path, const std::string& role, int channel);

LoadRecord read_load_record(const std::string& path, ChannelRoles roles);

struct StepDetection {
  double step_mass_kg = 0.0;     // mass poured per step
  double averaging_s = 20.0;     // the step's value: mean over the last averaging_s of its window
  double expected_window_s = 0;  // >0: warn when a window (pour start to next pour start) differs by > 10%
  double smoothing_s = 0.25;     // moving average used to find the pours
  std::vector<double> starts;    // given pour start times (s from the record start); empty: the record's marks, else detect
  bool use_marks = true;         // take the steps from the record's step channel when it has one
};

struct DetectedStep {
  int index = 0;                     // 1-based
  double start = 0.0, end = 0.0;     // step start (the previous window's end) and window end (next pour), s
  double filled = 0.0;               // when the loaded mass had settled at the step's level, s
  double average_from = 0.0;         // start of the averaging window, s
  double wall_mean = 0.0, base_mean = 0.0;  // kg, over the averaging window
  double wall_sd = 0.0, base_sd = 0.0;      // kg, sample standard deviation in the window
  double loaded_mass = 0.0;          // index * step mass, kg
  double measured_mass = 0.0;        // base - wall over the window, kg
  std::string note;                  // a window shorter or longer than expected, etc.
};

// Finds the filling steps as plateaus of the loaded mass (base minus wall,
// smoothed), each at least half a step mass above the last (or at the given
// pour start times), and takes each step's means over the end of its window.
// Throws LvmError when the record holds no step.
std::vector<DetectedStep> analyse_steps(const LoadRecord& r, const StepDetection& d);

}  // namespace sensors
