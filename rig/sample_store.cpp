#include "rig/sample_store.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace rig {

namespace {

std::runtime_error io_error(const std::string& path, const char* what) {
  return std::runtime_error(path + ": " + what + " (" + std::strerror(errno) + ")");
}

}  // namespace

SampleStore::SampleStore(int width) : width_(width) {
  if (width < 1) throw std::invalid_argument("sample store: width must be >= 1");
}

SampleStore::~SampleStore() {
  if (fd_ >= 0) ::close(fd_);
}

void SampleStore::use_file(const std::string& path, bool resume) {
  if (fd_ >= 0) throw std::logic_error("sample store: the record is already on " + path_);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw io_error(path, "cannot open the record file");
  path_ = path;
  file_rows_ = 0;
  if (resume) {
    std::vector<double>().swap(held_);  // the checkpoint's load() sets the record
    return;
  }
  if (::ftruncate(fd_, 0) != 0) throw io_error(path, "cannot truncate the record file");
  flush();  // rows recorded before: to the file
  std::vector<double>().swap(held_);  // without the room reserved for a record in memory
}

void SampleStore::append(const double* row) {
  held_.insert(held_.end(), row, row + width_);
  if (fd_ >= 0 && held_.size() >= kHeldRows * width_) flush();
}

void SampleStore::flush() const {
  if (fd_ < 0 || held_.empty()) return;
  const std::size_t bytes = held_.size() * sizeof(double);
  const off_t at = static_cast<off_t>(file_rows_ * width_ * sizeof(double));
  std::size_t done = 0;
  while (done < bytes) {
    const ssize_t n = ::pwrite(fd_, reinterpret_cast<const char*>(held_.data()) + done, bytes - done, at + static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw io_error(path_, "cannot write the record file");
    done += static_cast<std::size_t>(n);
  }
  file_rows_ += held_.size() / width_;
  held_.clear();
}

void SampleStore::read(std::size_t first, std::size_t count, double* out) const {
  if (first + count > rows()) throw std::out_of_range("sample store: rows past the record");
  const std::size_t w = static_cast<std::size_t>(width_);
  if (first < file_rows_) {
    const std::size_t from_file = std::min(count, file_rows_ - first);
    const std::size_t bytes = from_file * w * sizeof(double);
    std::size_t done = 0;
    while (done < bytes) {
      const ssize_t n = ::pread(fd_, reinterpret_cast<char*>(out) + done, bytes - done,
                                static_cast<off_t>(first * w * sizeof(double) + done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw io_error(path_, "cannot read the record file");
      done += static_cast<std::size_t>(n);
    }
    out += from_file * w;
    first += from_file;
    count -= from_file;
  }
  if (count > 0) std::copy_n(held_.data() + (first - file_rows_) * w, count * w, out);
}

void SampleStore::reserve(std::size_t rows) {
  if (fd_ < 0) held_.reserve(rows * width_);
}

void SampleStore::save(common::StateArchive& a, const std::string& pre) const {
  a.put_value(pre + "record_width", static_cast<std::int32_t>(width_));
  if (fd_ >= 0) {
    flush();
    // On the disk before the checkpoint that counts the rows (a power loss
    // must not leave a checkpoint counting rows the file never got).
    if (::fdatasync(fd_) != 0) throw io_error(path_, "cannot sync the record file");
    a.put_value(pre + "record_rows_on_file", static_cast<std::int64_t>(file_rows_));
  } else {
    a.put_view(pre + "record", held_);
  }
}

void SampleStore::replace(std::vector<double> rows) {
  if (rows.size() % width_ != 0) throw std::runtime_error("checkpoint: load-path record has the wrong shape");
  held_ = std::move(rows);
  file_rows_ = 0;
  if (fd_ >= 0) {
    if (::ftruncate(fd_, 0) != 0) throw io_error(path_, "cannot truncate the record file");
    flush();
  }
}

void SampleStore::load(const common::StateArchive& a, const std::string& pre) {
  if (a.get_value<std::int32_t>(pre + "record_width") != width_)
    throw std::runtime_error("checkpoint: load-path record has the wrong shape");
  if (a.has(pre + "record")) {
    std::vector<double> rows;
    a.get(pre + "record", rows);
    replace(std::move(rows));
    return;
  }
  const auto rows = static_cast<std::size_t>(a.get_value<std::int64_t>(pre + "record_rows_on_file"));
  if (fd_ < 0) throw std::runtime_error("checkpoint: the load-path record is in a file, and this run keeps it in memory");
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw io_error(path_, "cannot read the record file");
  const std::size_t need = rows * width_ * sizeof(double);
  if (static_cast<std::size_t>(st.st_size) < need)
    throw std::runtime_error(path_ + ": the record file holds " + std::to_string(st.st_size / (width_ * sizeof(double))) +
                             " samples, the checkpoint " + std::to_string(rows) +
                             " (the file was cut or replaced; without it the run cannot continue from the checkpoint)");
  if (::ftruncate(fd_, static_cast<off_t>(need)) != 0) throw io_error(path_, "cannot truncate the record file");
  held_.clear();
  file_rows_ = rows;
}

}  // namespace rig
