// A load path's record: one row of `width` numbers per sample period, kept
// in memory or appended to a file. On a file only the rows not yet written
// are held (a few seconds of record), so an hour-long experiment costs no
// more memory than a short one; the record is read back in blocks.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "common/state_archive.hpp"

namespace rig {

class SampleStore {
 public:
  explicit SampleStore(int width);
  ~SampleStore();
  SampleStore(const SampleStore&) = delete;
  SampleStore& operator=(const SampleStore&) = delete;

  // From now on the record goes to `path`: created, or cut to no rows (the
  // rows held so far go to it); with `resume`, left as it is for load().
  void use_file(const std::string& path, bool resume = false);
  bool on_file() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

  void append(const double* row);
  std::size_t rows() const { return file_rows_ + held_.size() / width_; }
  int width() const { return width_; }
  // Rows [first, first + count), row after row, into `out` (count * width numbers).
  void read(std::size_t first, std::size_t count, double* out) const;
  // Writes the held rows to the file (nothing in memory).
  void flush() const;
  void reserve(std::size_t rows);  // in memory: room for the planned record
  // The record becomes `rows` (row after row; on a file, written to it).
  void replace(std::vector<double> rows);

  // A checkpoint: in memory the rows themselves (viewed, not copied); on a
  // file the row count, after a flush. Loading a file's count cuts the file
  // back to it (what a restarted run continues from).
  void save(common::StateArchive& a, const std::string& prefix) const;
  void load(const common::StateArchive& a, const std::string& prefix);

 private:
  static constexpr std::size_t kHeldRows = 16384;  // 8 s at 2000 Hz
  int width_;
  std::string path_;
  int fd_ = -1;
  mutable std::vector<double> held_;  // rows after the file's (in memory: all rows)
  mutable std::size_t file_rows_ = 0;
};

}  // namespace rig
