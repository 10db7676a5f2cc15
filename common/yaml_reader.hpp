// Reading YAML input with precise errors: every refusal names the file, line,
// column and key path, and states what is allowed. Every input file's reader
// (scenes, experiments, sweeps) is built on it.
#pragma once
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "common/vec3.hpp"

namespace common {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Allowed interval of a number; open or closed at each end.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true, hi_open = true;  // open at the (infinite) defaults
  const char* unit = "";
  std::string describe() const;
  bool contains(double v) const;
};
Range positive(const char* unit);          // (0, inf)
Range non_negative(const char* unit);      // [0, inf)

class YamlReader {
 public:
  explicit YamlReader(std::string file_name) : file_(std::move(file_name)) {}
  // Keys whose value came from the command line (--set key=value): their
  // errors name the argument instead of a line of the file.
  void set_from_command_line(std::string key_path, std::string assignment) {
    command_line_[std::move(key_path)] = std::move(assignment);
  }
  const std::string& file() const { return file_; }

  // Parses text; YAML syntax errors become InputError with the position.
  YAML::Node parse(const std::string& text) const;

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key_path, const std::string& message) const;
  // Refuses keys not in `allowed`, suggesting the closest allowed one.
  void check_keys(const YAML::Node& map, const std::string& path, const std::vector<std::string>& allowed) const;
  void expect_map(const YAML::Node& node, const std::string& path) const;
  void expect_sequence(const YAML::Node& node, const std::string& path) const;
  const YAML::Node require(const YAML::Node& map, const std::string& key, const std::string& path) const;

  double number(const YAML::Node& node, const std::string& path, const Range& range) const;
  double number(const YAML::Node& map, const std::string& key, const std::string& path, const Range& range,
                double fallback) const;
  long long integer(const YAML::Node& node, const std::string& path, long long lo, long long hi) const;
  std::string string(const YAML::Node& node, const std::string& path) const;
  Vec3 vec3(const YAML::Node& node, const std::string& path) const;
  bool boolean(const YAML::Node& node, const std::string& path) const;

 private:
  std::string file_;
  std::map<std::string, std::string> command_line_;
};

// The whole text of a file; InputError "PATH: cannot open the file" if it cannot be read.
std::string read_text_file(const std::string& path);

// "a, b, c": names listed in a message.
std::string join_names(const std::vector<std::string>& names);

// Closest candidate by edit distance, or "" if nothing is close.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace common
