#include "common/yaml_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace common {

std::string Range::describe() const {
  std::ostringstream os;
  os.precision(6);
  os << (lo_open ? "(" : "[");
  if (std::isinf(lo)) os << "-inf"; else os << lo;
  os << ", ";
  if (std::isinf(hi)) os << "inf"; else os << hi;
  os << (hi_open ? ")" : "]");
  if (*unit) os << " " << unit;
  return os.str();
}

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

Range positive(const char* unit) { Range r; r.lo = 0.0; r.unit = unit; return r; }
Range non_negative(const char* unit) { Range r; r.lo = 0.0; r.lo_open = false; r.unit = unit; return r; }

YAML::Node YamlReader::parse(const std::string& text) const {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    std::ostringstream os;
    os << file_ << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": YAML syntax error: " << e.msg;
    throw InputError(os.str());
  }
}

void YamlReader::fail(const YAML::Node& at, const std::string& key_path, const std::string& message) const {
  std::ostringstream os;
  for (const auto& [key, assignment] : command_line_)
    if (key_path == key || key_path.rfind(key + ".", 0) == 0 || key_path.rfind(key + "[", 0) == 0) {
      os << "--set " << assignment << ": " << key_path << ": " << message;
      throw InputError(os.str());
    }
  os << file_;
  if (at.IsDefined() && at.Mark().line >= 0) os << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
  os << ": " << key_path << ": " << message;
  throw InputError(os.str());
}

static std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a YAML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file (" + std::strerror(errno) + ")");
  // An input file is a page or two; a huge one is not an input (and would be parsed whole).
  constexpr std::uintmax_t kLimit = 4u << 20;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kLimit)
  {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(size) / (1u << 20));
    throw InputError(path + ": " + buf + "; an input file is at most 4 MB (is it the right file?)");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // What YAML forbids or cannot mean, said plainly with the line.
  std::size_t line = 1, col = 1;
  bool at_line_start = true;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') { ++line; col = 1; at_line_start = true; continue; }
    if (c == '\t' && at_line_start)
      throw InputError(path + ":" + std::to_string(line) + ":" + std::to_string(col) +
                       ": a tab in the indentation (YAML indents with spaces only)");
    if (c != ' ' && c != '\t') at_line_start = false;
    if (c >= 0x80) {
      // UTF-8: a lead byte and its continuation bytes.
      const int extra = (c & 0xE0) == 0xC0 ? 1 : (c & 0xF0) == 0xE0 ? 2 : (c & 0xF8) == 0xF0 ? 3 : -1;
      bool ok = extra > 0 && i + extra < text.size();
      for (int k = 1; ok && k <= extra; ++k) ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
      const bool utf16_mark = i == 0 && text.size() >= 2 && (c == 0xFF || c == 0xFE) &&
                              static_cast<unsigned char>(text[1]) == (c == 0xFF ? 0xFE : 0xFF);
      if (!ok && !utf16_mark)
        throw InputError(path + ":" + std::to_string(line) + ":" + std::to_string(col) +
                         ": a byte that is not UTF-8 (a Latin-1 file? save it as UTF-8)");
      if (ok) i += extra;
      if (!ok) break;  // a UTF-16 byte-order mark: YAML's own reader takes it
    }
    ++col;
  }
  return text;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) { best_d = d; best = c; }
  }
  return best;
}

std::string join_names(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

static std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

void YamlReader::expect_map(const YAML::Node& node, const std::string& path) const {
  if (!node.IsMap()) fail(node, path, "expected a mapping (key: value pairs)");
}

void YamlReader::expect_sequence(const YAML::Node& node, const std::string& path) const {
  if (!node.IsSequence()) fail(node, path, "expected a list");
}

void YamlReader::check_keys(const YAML::Node& map, const std::string& path,
                            const std::vector<std::string>& allowed) const {
  expect_map(map, path.empty() ? "(top level)" : path);
  std::vector<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (!it->first.IsScalar()) fail(it->first, path.empty() ? "(top level)" : path, "a key must be a plain name");
    const std::string key = it->first.Scalar();
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) fail(it->first, child(path, key), "key given twice");
    seen.push_back(key);
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string msg = "unknown key '" + key + "'";
    const std::string guess = did_you_mean(key, allowed);
    if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
    msg += " (allowed: " + join_names(allowed) + ")";
    fail(it->first, child(path, key), msg);
  }
}

const YAML::Node YamlReader::require(const YAML::Node& map, const std::string& key, const std::string& path) const {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) fail(map, child(path, key), "required key is missing");
  return n;
}

double YamlReader::number(const YAML::Node& node, const std::string& path, const Range& range) const {
  if (!node.IsScalar()) fail(node, path, "expected a number in " + range.describe());
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(node, path, "'" + node.Scalar() + "' is not a number; expected a number in " + range.describe() +
                         " (SI units, no unit suffix)");
  }
  if (!range.contains(v)) {
    std::ostringstream os;
    os << node.Scalar() << " is out of range; allowed " << range.describe();
    fail(node, path, os.str());
  }
  return v;
}

double YamlReader::number(const YAML::Node& map, const std::string& key, const std::string& path,
                          const Range& range, double fallback) const {
  const YAML::Node n = map[key];
  if (!n.IsDefined()) return fallback;
  if (n.IsNull()) fail(n, child(path, key), "has no value (omit the key to use the default)");
  return number(n, child(path, key), range);
}

long long YamlReader::integer(const YAML::Node& node, const std::string& path, long long lo, long long hi) const {
  std::ostringstream allowed;
  allowed << "an integer in [" << lo << ", " << hi << "]";
  if (!node.IsScalar()) fail(node, path, "expected " + allowed.str());
  long long v = 0;
  try {
    v = node.as<long long>();
  } catch (const YAML::Exception&) {
    fail(node, path, "'" + node.Scalar() + "' is not " + allowed.str());
  }
  if (v < lo || v > hi) fail(node, path, node.Scalar() + " is out of range; allowed " + allowed.str());
  return v;
}

std::string YamlReader::string(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) fail(node, path, "expected a name");
  return node.Scalar();
}

bool YamlReader::boolean(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) fail(node, path, "expected true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail(node, path, "'" + node.Scalar() + "' is not true or false");
  }
}

Vec3 YamlReader::vec3(const YAML::Node& node, const std::string& path) const {
  if (!node.IsSequence() || node.size() != 3) fail(node, path, "expected a vector of three numbers [x, y, z]");
  Range any;
  return {number(node[0], path + "[0]", any), number(node[1], path + "[1]", any), number(node[2], path + "[2]", any)};
}

}  // namespace common
