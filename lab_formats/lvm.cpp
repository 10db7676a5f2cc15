#include "lab_formats/lvm.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>

#include "lab_formats/log_text.hpp"

namespace formats {

namespace detail {

[[noreturn]] void fail(const std::string& name, std::size_t line, const std::string& what) {
  throw LvmError(name + ":" + std::to_string(line) + ": " + what);
}

double parse_number(std::string s, char decimal, const std::string& name, std::size_t line) {
  if (s.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::string original = s;
  if (decimal != '.')
    for (char& c : s)
      if (c == decimal) c = '.';
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') {
    const char other = decimal == '.' ? ',' : '.';
    const bool swapped = original.find(other) != std::string::npos && original.find(decimal) == std::string::npos;
    fail(name, line, "'" + original + "' is not a number" +
                         (swapped ? std::string(" (the file's decimal separator is '") + decimal + "'; this uses '" + other + "')"
                                  : std::string()));
  }
  // LabVIEW writes NaN and Inf as words; a finite spelling beyond double is corruption.
  if (errno == ERANGE && std::isinf(v)) fail(name, line, "'" + s + "' is beyond the range of a double");
  return v;
}

// The whole text of a log file; `kind` names what it should be in the refusal of a directory.
std::string read_log_text(const std::string& path, const char* kind) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw LvmError(path + ": is a directory, not " + kind);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LvmError(path + ": cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace detail

using detail::fail;
using detail::parse_number;
using detail::read_log_text;

namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == sep) { out.push_back(cur); cur.clear(); }
    else if (c != '\r') cur.push_back(c);
  }
  out.push_back(cur);
  return out;
}

// A CSV field in double quotes (any quote in it doubled).
void append_quoted(std::string& out, const std::string& v) {
  out += '"';
  for (char c : v) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

// A count in a header field: a whole number in [lo, hi].
std::size_t parse_count(const std::string& s, char decimal, const std::string& name, std::size_t line, const char* key,
                        double lo, double hi) {
  const double v = parse_number(s, decimal, name, line);
  if (!(v >= lo && v <= hi) || v != std::floor(v))
    fail(name, line, std::string(key) + " must be a whole number from " + std::to_string(static_cast<long long>(lo)) + " to " +
                         std::to_string(static_cast<long long>(hi)) + ", not '" + s + "'");
  return static_cast<std::size_t>(v);
}

bool is_end_of_header(const std::string& line) { return line.rfind("***End_of_Header***", 0) == 0; }

}  // namespace

std::vector<double> LvmFile::column(std::size_t ch) const {
  std::vector<double> out;
  for (const auto& s : segments)
    if (ch < s.channels.size()) out.insert(out.end(), s.channels[ch].y.begin(), s.channels[ch].y.end());
  return out;
}

namespace {

// One pass over a LabVIEW Measurement File: the file header, then segments,
// each a channel header, a row of column names and data rows.
class LvmParser {
 public:
  LvmParser(const std::string& text, const std::string& name) : in_(text), name_(name) {}

  LvmFile parse() {
    file_header();
    while (segment()) {
    }
    if (f_.segments.empty()) fail(name_, ln_, "no data segment after the file header");
    return std::move(f_);
  }

 private:
  bool next(std::string& l) { return detail::next_line(in_, l, ln_); }

  // Tab-separated key/value pairs (the separator is not known yet).
  void file_header() {
    std::string line;
    if (!next(line) || line.rfind("LabVIEW Measurement", 0) != 0)
      fail(name_, 1, "not a LabVIEW Measurement File (first line must start with 'LabVIEW Measurement')");
    bool ended = false;
    while (next(line)) {
      if (is_end_of_header(line)) { ended = true; break; }
      const auto tab = line.find('\t');
      const std::string key = line.substr(0, tab);
      if (key.empty()) continue;
      f_.header[key] = tab == std::string::npos ? "" : split(line.substr(tab + 1), '\t')[0];
    }
    if (!ended) fail(name_, ln_, "file header has no ***End_of_Header***");
    if (f_.header.count("Separator")) {
      const std::string s = f_.header["Separator"];
      f_.separator = s == "Comma" ? ',' : s == "Tab" ? '\t' : s.size() == 1 ? s[0] : '\t';
    }
    if (f_.header.count("Decimal_Separator") && !f_.header["Decimal_Separator"].empty())
      f_.decimal_separator = f_.header["Decimal_Separator"][0];
    xcols_ = f_.header.count("X_Columns") ? f_.header["X_Columns"] : "One";
    if (xcols_ != "No" && xcols_ != "One" && xcols_ != "Multi")
      fail(name_, ln_, "X_Columns must be No, One or Multi, not '" + xcols_ + "'");
    sep_ = f_.separator;
    dec_ = f_.decimal_separator;
    stride_ = xcols_ == "Multi" ? 2 : 1;
    first_ = xcols_ == "Multi" ? 0 : 1;  // X_Value column first in One and No
  }

  // The channel header from `line` on; returns the channel count.
  std::size_t channel_header(std::string& line, LvmSegment& seg) {
    std::size_t channels = 0;
    bool ended = false;
    do {
      if (is_end_of_header(line)) { ended = true; break; }
      auto fields = split(line, sep_);
      const std::string key = fields[0];
      fields.erase(fields.begin());
      if (key == "Channels") {
        if (fields.empty()) fail(name_, ln_, "Channels has no value");
        // LabVIEW's limit is far below this; a larger count is a corrupt header.
        channels = parse_count(fields[0], dec_, name_, ln_, "Channels", 1, 65536);
      }
      if (key == "Samples")
        for (const std::string& v : fields)
          if (!v.empty()) (void)parse_count(v, dec_, name_, ln_, "Samples", 0, 1e15);
      seg.header[key] = fields;
      key_line_[key] = ln_;
    } while (next(line));
    if (!ended) fail(name_, ln_, "channel header has no ***End_of_Header***");
    if (channels == 0) fail(name_, ln_, "channel header has no Channels count");
    return channels;
  }

  // Each channel's name from the column names, unit and x axis from the header.
  void name_channels(const std::vector<std::string>& names, LvmSegment& seg) {
    for (std::size_t c = 0; c < seg.channels.size(); ++c) {
      const std::size_t col = first_ + c * stride_ + (stride_ - 1);
      if (col < names.size()) seg.channels[c].name = names[col];
      auto pick = [&](const char* key, std::size_t idx) -> std::string {
        auto it = seg.header.find(key);
        if (it == seg.header.end()) return "";
        // Multi X columns: one entry per channel pair (value, blank).
        const std::size_t k = xcols_ == "Multi" ? idx * 2 : idx;
        return k < it->second.size() ? it->second[k] : "";
      };
      seg.channels[c].unit = pick("Y_Unit_Label", c);
      const std::string x0 = pick("X0", c), dx = pick("Delta_X", c);
      seg.channels[c].x0 = x0.empty() ? 0.0 : parse_number(x0, dec_, name_, key_line_["X0"]);
      seg.channels[c].delta_x = dx.empty() ? 0.0 : parse_number(dx, dec_, name_, key_line_["Delta_X"]);
    }
  }

  // One data row into the segment's channels and comments.
  void data_row(const std::string& line, LvmSegment& seg, std::size_t names_line, bool has_comment) {
    const std::size_t channels = seg.channels.size();
    const auto fields = split(line, sep_);
    if (seg.comments.empty()) seg.first_data_line = ln_;
    // A row short of its channels is a cut one (LabVIEW keeps the separators
    // of empty fields; only the Comment field may be absent).
    const std::size_t needed = first_ + channels * stride_;
    if (fields.size() < needed)
      fail(name_, ln_, "a row of " + std::to_string(fields.size()) + " fields where the column names (line " +
                           std::to_string(names_line) + ") need " + std::to_string(needed) +
                           (in_.peek() == EOF ? ": the file ends inside it (cut short?)" : ": a cut or damaged row"));
    for (std::size_t c = 0; c < channels; ++c) {
      const std::size_t ycol = first_ + c * stride_ + (stride_ - 1);
      const double y = ycol < fields.size() ? parse_number(fields[ycol], dec_, name_, ln_) : std::nan("");
      seg.channels[c].y.push_back(y);
      if (xcols_ == "Multi") seg.channels[c].x.push_back(c * 2 < fields.size() ? parse_number(fields[c * 2], dec_, name_, ln_) : std::nan(""));
      else if (xcols_ == "One") seg.channels[c].x.push_back(fields.empty() ? std::nan("") : parse_number(fields[0], dec_, name_, ln_));
    }
    const std::size_t ccol = first_ + channels * stride_;
    seg.comments.push_back(has_comment && ccol < fields.size() ? fields[ccol] : "");
  }

  // The next segment; false when the file has none left.
  bool segment() {
    std::string line;
    // Skip blank lines before a channel header.
    bool have = false;
    while (next(line)) {
      bool blank = true;
      for (char c : line) if (c != sep_ && c != ' ' && c != '\t') blank = false;
      if (!blank) { have = true; break; }
    }
    if (!have) return false;
    LvmSegment seg;
    key_line_.clear();
    const std::size_t channels = channel_header(line, seg);
    if (!next(line)) return false;
    const std::size_t names_line = ln_;
    const auto names = split(line, sep_);
    const bool has_comment = !names.empty() && names.back() == "Comment";
    seg.channels.resize(channels);
    name_channels(names, seg);
    // Data rows until a blank line or the next segment's header.
    std::streampos mark = in_.tellg();
    std::size_t mark_ln = ln_;
    while (next(line)) {
      if (line.rfind("Channels", 0) == 0 || line.rfind("Notes", 0) == 0) {  // a new segment
        in_.seekg(mark);
        ln_ = mark_ln;
        break;
      }
      bool blank = true;
      for (char c : line) if (c != sep_ && c != ' ') blank = false;
      if (blank) break;
      data_row(line, seg, names_line, has_comment);
      mark = in_.tellg();
      mark_ln = ln_;
    }
    f_.segments.push_back(std::move(seg));
    return true;
  }

  std::istringstream in_;
  const std::string& name_;
  std::size_t ln_ = 0;
  LvmFile f_;
  std::string xcols_;
  char sep_ = '\t', dec_ = '.';
  std::size_t stride_ = 1, first_ = 1;
  std::map<std::string, std::size_t> key_line_;  // where each channel-header row is, for messages
};

}  // namespace

LvmFile parse_lvm(const std::string& text, const std::string& name) {
  // A text log holds no NUL byte: one means binary data or a torn write.
  if (const auto nul = text.find('\0'); nul != std::string::npos) {
    const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + nul, '\n'));
    fail(name, line, "a NUL byte at offset " + std::to_string(nul) + " (binary data in a text log)");
  }
  return LvmParser(text, name).parse();
}

LvmFile read_lvm(const std::string& path) { return parse_lvm(read_log_text(path, "a LabVIEW measurement file"), path); }

namespace {

// The numbers go out through std::to_chars: the same characters as printf's
// %.6f and %.9g (both correctly rounded), without printf's format parsing.
void append_lvm_number(std::string& out, double v, char dec) {
  if (std::isnan(v)) {
    out += "NaN";
    return;
  }
  char buf[64];
  const std::size_t at = out.size();
  if (v != 0.0 && std::fabs(v) < 1e-4) {
    // LabVIEW: mantissa with 6 decimals, exponent without '+' or leading zeros.
    int e = static_cast<int>(std::floor(std::log10(std::fabs(v))));
    double m = v / std::pow(10.0, e);
    char* end = std::to_chars(buf, buf + sizeof buf - 1, m, std::chars_format::fixed, 6).ptr;
    *end = '\0';
    if (std::fabs(std::strtod(buf, nullptr)) >= 10.0) {
      ++e;
      m = v / std::pow(10.0, e);
      end = std::to_chars(buf, buf + sizeof buf - 1, m, std::chars_format::fixed, 6).ptr;
    }
    out.append(buf, end);
    out += 'E';
    end = std::to_chars(buf, buf + sizeof buf, e).ptr;
    out.append(buf, end);
  } else {
    const char* end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6).ptr;
    const std::string_view text(buf, static_cast<std::size_t>(end - buf));
    if (text == "-0.000000") out += "0.000000";
    else out += text;
  }
  for (std::size_t i = at; i < out.size(); ++i)
    if (out[i] == '.') out[i] = dec;
}

}  // namespace

std::string lvm_number(double v, char dec) {
  std::string s;
  append_lvm_number(s, v, dec);
  return s;
}

LvmColumns columns_of(const LvmTable& t) {
  LvmColumns v;
  v.names = t.names;
  v.units = t.units;
  for (const auto& c : t.columns) v.columns.emplace_back(c);
  for (std::size_t r = 0; r < t.comments.size(); ++r)
    if (!t.comments[r].empty()) v.comments.emplace(r, t.comments[r]);
  v.rate_hz = t.rate_hz;
  return v;
}

namespace {

std::size_t row_count(const LvmColumns& t) { return t.columns.empty() ? 0 : t.columns[0].size(); }

void lvm_header(std::string& out, const LvmColumns& t, std::size_t rows, const LvmWriteOptions& o) {
  const std::size_t n = t.names.size();
  const char d = o.decimal_separator;
  auto line = [&](const std::string& s) { out += s; out += "\r\n"; };  // LabVIEW on Windows writes CRLF
  line("LabVIEW Measurement\t");
  line("Writer_Version\t2");
  line("Reader_Version\t2");
  line("Separator\tTab");
  line(std::string("Decimal_Separator\t") + d);
  line("Multi_Headings\tNo");
  line("X_Columns\tOne");
  line("Time_Pref\tRelative");
  line("Operator\t" + o.operator_name);
  line("Date\t" + o.date);
  line("Time\t" + o.time);
  line("***End_of_Header***\t");
  line("\t");
  auto row = [&](const std::string& key, const std::string& value) {
    std::string s = key;
    for (std::size_t c = 0; c < n; ++c) s += "\t" + value;
    line(s + "\t");
  };
  {
    std::string s = "Channels\t" + std::to_string(n);
    for (std::size_t c = 1; c < n; ++c) s += "\t";
    line(s + "\t");
  }
  row("Samples", std::to_string(rows));
  row("Date", o.date);
  row("Time", o.time);
  {
    std::string s = "Y_Unit_Label";
    for (std::size_t c = 0; c < n; ++c) s += "\t" + (c < t.units.size() ? t.units[c] : std::string());
    line(s + "\t");
  }
  row("X_Dimension", "Time");
  std::string x0 = "0.0000000000000000E+0";
  for (char& c : x0) if (c == '.') c = d;
  row("X0", x0);
  row("Delta_X", lvm_number(1.0 / t.rate_hz, d));
  {
    std::string s = "***End_of_Header***";
    for (std::size_t c = 0; c <= n; ++c) s += "\t";
    line(s);
  }
  {
    std::string s = "X_Value";
    for (std::size_t c = 0; c < n; ++c) s += "\t" + t.names[c];
    line(s + "\tComment");
  }
}

void catman_header(std::string& out, const LvmColumns& t, const CsvOptions& o) {
  const char s = o.separator;
  out += "\"Time\"";
  for (const auto& name : t.names) { out += s; out += '"'; out += name; out += '"'; }
  out += s;
  out += "\"Comment\"\r\n\"s\"";
  for (std::size_t c = 0; c < t.names.size(); ++c) {
    out += s; out += '"'; out += c < t.units.size() ? t.units[c] : std::string(); out += '"';
  }
  out += s;
  out += "\"\"\r\n";
}

}  // namespace

// Text goes to the stream through a buffer of about a megabyte.
struct RecordWriter::Impl {
  std::ofstream file;
  std::ostream* out = nullptr;
  std::string path, buf;
  void maybe_flush() {
    if (buf.size() >= (1u << 20)) flush();
  }
  void flush() {
    out->write(buf.data(), static_cast<std::streamsize>(buf.size()));
    buf.clear();
  }
};

RecordWriter::RecordWriter(Format format, const std::string& path, std::ostream* stream, const LvmColumns& layout,
                           std::size_t rows, const LvmWriteOptions& lvm, const CsvOptions& csv)
    : format_(format), layout_(layout), rows_(rows), lvm_(lvm), csv_(csv), impl_(std::make_unique<Impl>()) {
  layout_.columns.clear();
  impl_->path = path;
  if (stream) {
    impl_->out = stream;
  } else {
    impl_->file.open(path, std::ios::binary);
    if (!impl_->file) throw LvmError(path + ": cannot write the file" + " (" + std::strerror(errno) + ")");
    impl_->out = &impl_->file;
  }
  impl_->buf.reserve((1u << 20) + 4096);
  if (format_ == Format::Lvm) lvm_header(impl_->buf, layout_, rows_, lvm_);
  else catman_header(impl_->buf, layout_, csv_);
  comment_ = layout_.comments.begin();
}

RecordWriter::~RecordWriter() = default;

void RecordWriter::append(std::span<const std::span<const double>> columns) {
  const std::size_t n = columns.size();
  const std::size_t block = n ? columns[0].size() : 0;
  if (n != layout_.names.size()) throw LvmError(impl_->path + ": a block with the wrong number of columns");
  if (written_ + block > rows_) throw LvmError(impl_->path + ": more rows than the header announces");
  std::string& out = impl_->buf;
  char buf[64];
  const char s = csv_.separator;
  auto num = [&](double v) {  // printf's %.9g
    const char* end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9).ptr;
    for (char* c = buf; c != end; ++c) if (*c == '.') *c = csv_.decimal_separator;
    out.append(buf, static_cast<std::size_t>(end - buf));
  };
  for (std::size_t j = 0; j < block; ++j) {
    const std::size_t r = written_ + j;
    while (comment_ != layout_.comments.end() && comment_->first < r) ++comment_;
    const bool has_comment = comment_ != layout_.comments.end() && comment_->first == r && !comment_->second.empty();
    if (format_ == Format::Lvm) {
      const char d = lvm_.decimal_separator;
      append_lvm_number(out, r / layout_.rate_hz, d);
      for (std::size_t c = 0; c < n; ++c) {
        out += '\t';
        append_lvm_number(out, columns[c][j], d);
      }
      // Every row has the Comment field the header declares, empty or not (readers
      // such as lvm_read need rows of one width).
      out += '\t';
      if (has_comment) out += comment_->second;
    } else {
      num(r / layout_.rate_hz);
      for (std::size_t c = 0; c < n; ++c) { out += s; num(columns[c][j]); }
      out += s;
      if (has_comment) append_quoted(out, comment_->second);
    }
    out += "\r\n";
    impl_->maybe_flush();
  }
  written_ += block;
}

void RecordWriter::close() {
  if (written_ != rows_) throw LvmError(impl_->path + ": " + std::to_string(written_) + " rows written, the header announces " + std::to_string(rows_));
  impl_->flush();
  impl_->out->flush();
  if (!*impl_->out) throw LvmError(impl_->path + ": write failed" + " (" + std::strerror(errno) + ")");
  if (impl_->file.is_open()) impl_->file.close();
}

std::string format_lvm(const LvmTable& t, const LvmWriteOptions& o) {
  std::ostringstream os;
  const LvmColumns c = columns_of(t);
  RecordWriter w(RecordWriter::Format::Lvm, "(memory)", &os, c, row_count(c), o, CsvOptions{});
  w.append(c.columns);
  w.close();
  return os.str();
}

void write_lvm(const std::string& path, const LvmColumns& t, const LvmWriteOptions& o) {
  RecordWriter w(RecordWriter::Format::Lvm, path, nullptr, t, row_count(t), o, CsvOptions{});
  w.append(t.columns);
  w.close();
}

void write_lvm(const std::string& path, const LvmTable& t, const LvmWriteOptions& o) { write_lvm(path, columns_of(t), o); }

void write_catman_csv(const std::string& path, const LvmColumns& t, const CsvOptions& o) {
  RecordWriter w(RecordWriter::Format::CatmanCsv, path, nullptr, t, row_count(t), LvmWriteOptions{}, o);
  w.append(t.columns);
  w.close();
}

void write_catman_csv(const std::string& path, const LvmTable& t, const CsvOptions& o) {
  write_catman_csv(path, columns_of(t), o);
}

}  // namespace formats
