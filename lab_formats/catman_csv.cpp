// Reading HBM catman CSV exports (declared in formats/lvm.hpp with the writers).
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "lab_formats/log_text.hpp"
#include "lab_formats/lvm.hpp"

namespace formats {

using detail::fail;
using detail::parse_number;
using detail::read_log_text;

std::vector<std::string> split_csv_fields(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
      else if (c == '"') quoted = false;
      else cur += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

LvmTable read_catman_csv(const std::string& path, const CsvReadOptions& o) {
  return parse_catman_csv(read_log_text(path, "a CSV file"), path, o);
}

namespace {

// Characters outside double quotes.
std::size_t count_unquoted(const std::string& line, char c) {
  std::size_t n = 0;
  bool quoted = false;
  for (char x : line) {
    if (x == '"') quoted = !quoted;
    else if (!quoted && x == c) ++n;
  }
  return n;
}

bool is_number(const std::string& f) {
  if (f.empty()) return false;
  std::string s = f;
  for (char& c : s)
    if (c == ',') c = '.';
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0';
}

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The names row: the separator (given or found), the channels between the
// time column and an optional comment column.
struct CatmanColumns {
  char sep = 0;
  std::vector<std::string> names;
  std::size_t channels = 0;
  bool has_comment = false;
};

CatmanColumns read_names_row(const std::string& line, const std::string& path, char separator) {
  CatmanColumns c;
  c.sep = separator;
  if (!c.sep) {
    for (char s : {';', '\t', ','})
      if (count_unquoted(line, s) > 0) { c.sep = s; break; }
    if (!c.sep) fail(path, 1, "no ';', tab or ',' between the column names (a single column, or another separator: give --separator)");
  }
  c.names = split_csv_fields(line, c.sep);
  c.has_comment = c.names.size() >= 2 && lowercase(c.names.back()) == "comment";
  c.channels = c.names.size() - 1 - (c.has_comment ? 1 : 0);
  if (c.names.size() < 2 || c.channels == 0)
    fail(path, 1, "expected a time column and at least one channel (found " + std::to_string(c.names.size()) + " column(s) with separator '" +
                      (c.sep == '\t' ? std::string("tab") : std::string(1, c.sep)) + "')");
  return c;
}

// A data row with another number of fields than the names row: why, as far as can be told.
[[noreturn]] void fail_row_width(const CatmanColumns& c, std::size_t fields, bool at_end, const std::string& path, std::size_t ln) {
  const std::size_t want = c.names.size();
  std::string why = at_end && fields < want ? ": the file ends inside it (cut short?)" : "";
  if (why.empty() && c.sep == ',' && fields > want)
    why = ": with ',' between fields the numbers cannot have a decimal comma (a German-locale export uses ';'; give --separator)";
  if (why.empty() && c.sep == ';' && fields < want) why = ": a cut or damaged row";
  fail(path, ln, "a row of " + std::to_string(fields) + " fields where the names row (line 1) has " + std::to_string(want) + why);
}

// The decimal mark, from the first number of the row with a fraction (0: none yet).
char decimal_of_row(const std::vector<std::string>& f, std::size_t channels, const std::string& path, std::size_t ln) {
  for (std::size_t c = 0; c <= channels; ++c) {
    const bool comma = f[c].find(',') != std::string::npos, point = f[c].find('.') != std::string::npos;
    if (comma && point) fail(path, ln, "'" + f[c] + "' holds both '.' and ',': give --decimal");
    if (comma) return ',';
    if (point) return '.';
  }
  return 0;
}

// The rate from the first two times; after that, a uniform clock (a jump is a gap or rows lost).
void check_clock(const std::vector<double>& time, const std::string& field, LvmTable& t, const std::string& path, std::size_t ln) {
  const std::size_t k = time.size();
  if (k == 2) {
    const double step = time[1] - time[0];
    if (!(step > 0.0) || !std::isfinite(step))
      fail(path, ln, "the time column does not increase (" + std::to_string(time[0]) + ", then " + field + ")");
    t.rate_hz = 1.0 / step;
  } else if (k > 2) {
    const double expected = time[0] + (k - 1) / t.rate_hz;
    if (std::fabs(time[k - 1] - expected) > 0.5 / t.rate_hz)
      fail(path, ln, "time " + field + " where the sample interval " + std::to_string(1.0 / t.rate_hz) + " s gives " +
                         std::to_string(expected) + " (rows missing, or a gap in the record)");
  }
}

}  // namespace

LvmTable parse_catman_csv(const std::string& text, const std::string& path, const CsvReadOptions& o) {
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw LvmError(path + ": a NUL byte at offset " + std::to_string(nul) + " (binary data in a text log)");
  std::istringstream in(text);
  std::string line;
  std::size_t ln = 0;
  auto next = [&](std::string& l) { return detail::next_line(in, l, ln); };
  if (!next(line) || line.empty()) fail(path, 1, "empty file (expected a row of channel names)");
  const CatmanColumns cols = read_names_row(line, path, o.separator);
  const std::size_t channels = cols.channels;
  LvmTable t;
  for (std::size_t c = 1; c <= channels; ++c) t.names.push_back(cols.names[c]);
  t.columns.resize(channels);
  char dec = o.decimal_separator;
  if (!dec && cols.sep == ',') dec = '.';  // a decimal comma cannot share the separator
  std::vector<double> time;
  bool units_checked = false, blank_seen = false;
  std::size_t blank_line = 0;
  while (next(line)) {
    if (line.empty()) {
      if (!blank_seen) blank_line = ln;
      blank_seen = true;
      continue;
    }
    const auto f = split_csv_fields(line, cols.sep);
    if (!units_checked) {
      units_checked = true;
      // A units row has a time unit, not a time.
      if (!f.empty() && !is_number(f[0])) {
        if (f.size() != cols.names.size())
          fail(path, ln, "a units row of " + std::to_string(f.size()) + " fields where the names row has " + std::to_string(cols.names.size()));
        for (std::size_t c = 1; c <= channels; ++c) t.units.push_back(f[c]);
        continue;
      }
    }
    if (blank_seen) fail(path, blank_line, "a blank line inside the data (rows follow on line " + std::to_string(ln) + ")");
    if (f.size() != cols.names.size()) fail_row_width(cols, f.size(), in.peek() == EOF, path, ln);
    if (!dec) dec = decimal_of_row(f, channels, path, ln);
    const char d = dec ? dec : '.';
    if (t.first_data_line == 0) t.first_data_line = ln;
    time.push_back(parse_number(f[0], d, path, ln));
    for (std::size_t c = 0; c < channels; ++c) {
      const double v = parse_number(f[c + 1], d, path, ln);
      if (std::isnan(v) && f[c + 1].empty()) fail(path, ln, "no value for channel '" + t.names[c] + "' (an empty field)");
      t.columns[c].push_back(v);
    }
    t.comments.push_back(cols.has_comment ? f.back() : std::string());
    check_clock(time, f[0], t, path, ln);
  }
  if (time.empty()) fail(path, ln, "no data rows");
  return t;
}

}  // namespace formats
