// LabVIEW Measurement Files (.lvm, text), as LabVIEW's "Write To Measurement
// File" writes them (Writer_Version 2), following NI's published LVM format:
// file header, one channel header per segment, a column-name row, data rows
// with LabVIEW's number formatting and an optional Comment column. The reader
// also takes what LabVIEW writes in the wild: a decimal comma, Writer_Version
// 0.92, one or several X columns, empty fields, a `Samples` count covering only
// the first block of a continuously logged file, several segments.
#pragma once
#include <iosfwd>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace formats {

struct LvmError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct LvmChannel {
  std::string name;
  std::string unit;
  double x0 = 0.0, delta_x = 0.0;
  std::vector<double> x;  // its X column (X_Columns One or Multi); empty when X_Columns No
  std::vector<double> y;  // NaN where a field was empty
};

struct LvmSegment {
  std::map<std::string, std::vector<std::string>> header;  // the channel header rows, per channel
  std::vector<LvmChannel> channels;
  std::vector<std::string> comments;                        // per row, "" when none
  std::size_t first_data_line = 0;                          // file line of its first row (rows are consecutive lines)
};

struct LvmFile {
  std::map<std::string, std::string> header;  // file header: Writer_Version, Date, Operator, ...
  char decimal_separator = '.';
  char separator = '\t';
  std::vector<LvmSegment> segments;
  // Rows of all segments, channel by channel (a continuous log read whole).
  std::vector<double> column(std::size_t channel) const;
};

LvmFile read_lvm(const std::string& path);
LvmFile parse_lvm(const std::string& text, const std::string& name);

struct LvmWriteOptions {
  char decimal_separator = ',';  // the lab's Finnish-locale Windows LabVIEW writes a comma
  std::string operator_name = "rig emulator";
  std::string date = "2026/12/14";        // yyyy/mm/dd
  std::string time = "00:00:00,000000";   // hh:mm:ss with fraction
};

// One segment with a shared time column (X_Columns One), `rate_hz` samples/s.
struct LvmTable {
  std::vector<std::string> names, units;
  std::vector<std::vector<double>> columns;  // equal lengths
  std::vector<std::string> comments;         // per row ("" for none); may be empty
  double rate_hz = 2000.0;
  std::size_t first_data_line = 0;           // read from a file: the line of row 0 (rows are consecutive lines)
};

// What the writers read: borrowed columns of equal length (the record is not
// copied) and comments only on the rows that have one. The writers stream row
// by row, so writing a long record costs no memory beyond a small buffer.
struct LvmColumns {
  std::vector<std::string> names, units;
  std::vector<std::span<const double>> columns;
  std::map<std::size_t, std::string> comments;  // row -> comment
  double rate_hz = 2000.0;
};
// A view of `table` (which must outlive it).
LvmColumns columns_of(const LvmTable& table);

std::string format_lvm(const LvmTable& table, const LvmWriteOptions& options);
void write_lvm(const std::string& path, const LvmTable& table, const LvmWriteOptions& options);
void write_lvm(const std::string& path, const LvmColumns& table, const LvmWriteOptions& options);
// LabVIEW's formatting: 6 decimals, exponent form for magnitudes below 1e-4.
std::string lvm_number(double v, char decimal_separator);

// HBM catman-style CSV export: a row of quoted channel names, a row of units,
// then the data; separators configurable (catman's German/Finnish default: ';' and ',').
struct CsvOptions {
  char separator = ';';
  char decimal_separator = ',';
};
void write_catman_csv(const std::string& path, const LvmTable& table, const CsvOptions& options);
void write_catman_csv(const std::string& path, const LvmColumns& table, const CsvOptions& options);

// A long record written block by block, as .lvm or catman CSV: the header
// (with the row count, known up front) at construction, then the rows in
// order; `layout` gives the names, units, rate and comments (its columns are
// not used). close() checks that every announced row came.
class RecordWriter {
 public:
  enum class Format { Lvm, CatmanCsv };
  // To `path`, or to `stream` if given (then `path` names it in messages).
  RecordWriter(Format format, const std::string& path, std::ostream* stream, const LvmColumns& layout, std::size_t rows,
               const LvmWriteOptions& lvm, const CsvOptions& csv);
  ~RecordWriter();
  // The next rows: one span per channel, all of the same length.
  void append(std::span<const std::span<const double>> columns);
  void close();

 private:
  struct Impl;
  Format format_;
  LvmColumns layout_;
  std::size_t rows_, written_ = 0;
  LvmWriteOptions lvm_;
  CsvOptions csv_;
  std::map<std::size_t, std::string>::const_iterator comment_;
  std::unique_ptr<Impl> impl_;
};
// Reading a catman export: 0 finds the character from the file. catman
// writes a row of channel names (the first is the time), optionally a row of
// units, optionally a last Comment column, with ';' and ',' in a German or
// Finnish locale and ',' and '.' in an English one. The layout is found from
// the file: the separator from the names row (';', then tab, then ','), a
// units row when the second row's time field is not a number, a Comment
// column when the last name says so, the decimal separator from the numbers.
// What cannot be told apart is refused with the line and the reason.
struct CsvReadOptions {
  char separator = 0;
  char decimal_separator = 0;
};
LvmTable read_catman_csv(const std::string& path, const CsvReadOptions& options = {});
// The same from text; `name` is the file name used in messages.
LvmTable parse_catman_csv(const std::string& text, const std::string& name, const CsvReadOptions& options = {});

// A CSV line's fields: a field in double quotes may hold the separator, and ""
// inside it stands for one quote; the quotes are taken off.
std::vector<std::string> split_csv_fields(const std::string& line, char separator);

}  // namespace formats
