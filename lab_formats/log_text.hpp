// What the lab-file readers share (formats/lvm.cpp, formats/catman_csv.cpp):
// a log's whole text, its lines, and a number in the file's decimal separator, refused
// with the file and line when it is not one.
#pragma once
#include <cstddef>
#include <istream>
#include <string>

namespace formats::detail {

[[noreturn]] void fail(const std::string& name, std::size_t line, const std::string& what);
double parse_number(std::string s, char decimal, const std::string& name, std::size_t line);
// `kind` names what the file should be, for the refusal of a directory.
std::string read_log_text(const std::string& path, const char* kind);

// The next line of `in` without its line end (LF or CR LF), counting it in `number`.
inline bool next_line(std::istream& in, std::string& line, std::size_t& number) {
  if (!std::getline(in, line)) return false;
  ++number;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

}  // namespace formats::detail
