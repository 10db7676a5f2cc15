// Shared helpers for the tests that run the rig program: a command's output
// and exit status, a file's text, and a CSV file's rows by column name.
#pragma once
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace rigtest {

struct CommandResult {
  int status = -1;   // the exit status (-1: it did not exit)
  std::string text;  // stdout and stderr together
};

inline CommandResult run_command(const std::string& cmd) {
  CommandResult r;
  if (FILE* p = popen((cmd + " 2>&1").c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) r.text += buf;
    const int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  return r;
}

#ifdef RIG_BINARY
// `rig ARGS`.
inline CommandResult run_rig(const std::string& args) { return run_command(std::string(RIG_BINARY) + " " + args); }
#endif

inline std::string file_text(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The rows of a CSV file (no quoted commas) as column name -> text.
inline std::vector<std::map<std::string, std::string>> csv_rows(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (header.empty()) {
      header = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace rigtest
