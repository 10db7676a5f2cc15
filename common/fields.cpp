#include "common/fields.hpp"

#include <cmath>

namespace common {

std::string number_text(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

std::string scalar_text(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_of(",:{}[]#&*!|>'\"%@`\\") == std::string::npos && s.front() != ' ' &&
                     s.back() != ' ' && s.front() != '-' && s.front() != '?' && s != "~" && s != "null" && s != "true" && s != "false";
  if (plain) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string range_text(const Range& r) {
  if (std::isinf(r.lo) && std::isinf(r.hi)) return "";
  Range bare = r;
  bare.unit = "";
  return bare.describe();
}

namespace {
std::string cell(const std::string& s) { return s.empty() ? " " : s; }
}  // namespace

std::string markdown_table(const std::string& title, const std::string& doc, const std::vector<KeyRow>& rows) {
  std::string out = "### " + title + "\n\n";
  if (!doc.empty()) out += doc + "\n\n";
  out += "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& k : rows)
    out += "| `" + k.key + "` | " + k.type + " | " + cell(k.unit) + " | " + cell(k.value) + " | " + cell(k.allowed) + " | " +
           cell(k.doc) + " |\n";
  return out + "\n";
}

std::string annotated_yaml(const std::vector<KeyRow>& rows, const std::string& indent, const std::string& first_indent) {
  std::string out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const KeyRow& k = rows[i];
    std::string line = (i == 0 ? first_indent : indent) + (k.set ? "" : "# ") + k.key + ": " + k.value;
    std::string note = k.unit;
    if (!k.allowed.empty()) note += (note.empty() ? "" : ", ") + std::string(k.type == "one of" ? "one of " : "in ") + k.allowed;
    if (!k.doc.empty()) note += (note.empty() ? "" : "; ") + k.doc;
    if (line.size() < 36) line.resize(36, ' ');
    out += line + "  # " + note + "\n";
  }
  return out;
}

}  // namespace common
