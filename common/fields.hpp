// One declaration per input key. A section of an input file (tube, protocol,
// shortcuts, a sensor path, ...) is a table of its keys next to the struct it
// fills: key, member, type, unit, allowed range, one line of documentation.
// The default is the struct's own. The table drives the key check (with its
// suggestions), the reader, the resolved writer and the key reference
// (`rig reference`, docs/reference.md), so adding a key is one line here plus
// its use. Limits that depend on other sections (a grain smaller than the
// tube) are checked by the file's reader after the table has read.
#pragma once
#include <algorithm>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/yaml_reader.hpp"

namespace common {

// A number as the resolved files write it (ten significant digits).
std::string number_text(double v);
// Text as a YAML scalar: plain when it can be, else double-quoted.
std::string scalar_text(const std::string& s);
// "(0, inf) m" without the unit; "" for an unbounded range.
std::string range_text(const Range& r);

template <class S>
struct Field {
  std::string key, type, unit, allowed, doc;
  bool required = false;
  std::function<void(const YamlReader&, const YAML::Node&, const std::string& path, S&)> read;
  // The value as YAML text; nullopt for an optional left to its rule.
  std::function<std::optional<std::string>(const S&)> write;
  std::string default_rule;  // for an optional: what holds when it is not given
};

template <class S>
class Section {
 public:
  explicit Section(std::string name, std::string doc = "") : name_(std::move(name)), doc_(std::move(doc)) {}
  const std::string& name() const { return name_; }
  const std::string& doc() const { return doc_; }
  const std::vector<Field<S>>& fields() const { return fields_; }

  // `access` is a member pointer (&S::gap) or a callable S& -> T& for a
  // nested member ([](S& s) -> double& { return s.dem.sleep_time; }).
  // `scale`: the member holds the value times this (a drift given in kg/s, held in N/s).
  template <class A>
  Section& number(const char* key, A access, Range range, const char* doc, double scale = 1.0) {
    Field<S>& f = add(key, "number", range.unit, range_text(range), doc);
    f.read = [access, range, scale](const YamlReader& r, const YAML::Node& n, const std::string& path, S& s) {
      ref(access, s) = scale * r.number(n, path, range);
    };
    f.write = [access, scale](const S& s) { return std::optional<std::string>(number_text(cref(access, s) / scale)); };
    return *this;
  }
  // `zero_is_rule`: a 0 in the file also leaves it to its rule (files that
  // spelt "unset" as 0 still read).
  template <class A>
  Section& optional_number(const char* key, A access, Range range, const char* default_rule, const char* doc,
                           bool zero_is_rule = false) {
    Field<S>& f = add(key, "number", range.unit, range_text(range), doc);
    f.default_rule = default_rule;
    f.read = [access, range, zero_is_rule](const YamlReader& r, const YAML::Node& n, const std::string& path, S& s) {
      const double v = r.number(n, path, range);
      if (zero_is_rule && v == 0.0) ref(access, s).reset();
      else ref(access, s) = v;
    };
    f.write = [access](const S& s) -> std::optional<std::string> {
      const auto& v = cref(access, s);
      if (!v) return std::nullopt;
      return number_text(*v);
    };
    return *this;
  }
  template <class A>
  Section& integer(const char* key, A access, long long lo, long long hi, const char* doc) {
    Field<S>& f = add(key, "integer", "", "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]", doc);
    f.read = [access, lo, hi](const YamlReader& r, const YAML::Node& n, const std::string& path, S& s) {
      using T = std::remove_reference_t<decltype(ref(access, s))>;
      ref(access, s) = static_cast<T>(r.integer(n, path, lo, hi));
    };
    f.write = [access](const S& s) { return std::optional<std::string>(std::to_string(cref(access, s))); };
    return *this;
  }
  template <class A>
  Section& flag(const char* key, A access, const char* doc) {
    Field<S>& f = add(key, "true/false", "", "", doc);
    f.read = [access](const YamlReader& r, const YAML::Node& n, const std::string& path, S& s) {
      ref(access, s) = r.boolean(n, path);
    };
    f.write = [access](const S& s) { return std::optional<std::string>(cref(access, s) ? "true" : "false"); };
    return *this;
  }
  template <class A>
  Section& text(const char* key, A access, const char* doc) {
    Field<S>& f = add(key, "text", "", "", doc);
    f.read = [access](const YamlReader& r, const YAML::Node& n, const std::string& path, S& s) {
      ref(access, s) = r.string(n, path);
    };
    f.write = [access](const S& s) { return std::optional<std::string>(scalar_text(cref(access, s))); };
    return *this;
  }
  // Three numbers, [x, y, z].
  template <class A>
  Section& vector3(const char* key, A access, const char* unit, const char* doc) {
    Field<S>& f = add(key, "[x, y, z]", unit, "", doc);
    f.read = [access](const YamlReader& r, const YAML::Node& n, const std::string& path, S& s) { ref(access, s) = r.vec3(n, path); };
    f.write = [access](const S& s) {
      const auto& v = cref(access, s);
      return std::optional<std::string>("[" + number_text(v.x) + ", " + number_text(v.y) + ", " + number_text(v.z) + "]");
    };
    return *this;
  }
  // One of named values (an enum, or a flag spelt as two words).
  template <class A, class E>
  Section& choice(const char* key, A access, std::vector<std::pair<std::string, E>> names, const char* doc) {
    std::string allowed;
    for (const auto& [word, v] : names) allowed += (allowed.empty() ? "" : ", ") + scalar_text(word);
    Field<S>& f = add(key, "one of", "", allowed, doc);
    f.read = [access, names, allowed](const YamlReader& r, const YAML::Node& n, const std::string& path, S& s) {
      const std::string word = r.string(n, path);
      for (const auto& [w, v] : names)
        if (w == word) {
          ref(access, s) = v;
          return;
        }
      r.fail(n, path, "'" + word + "' is not allowed (allowed: " + allowed + ")");
    };
    f.write = [access, names](const S& s) -> std::optional<std::string> {
      for (const auto& [w, v] : names)
        if (v == cref(access, s)) return scalar_text(w);
      return std::nullopt;
    };
    return *this;
  }
  // The last key added must be given.
  Section& required() {
    fields_.back().required = true;
    return *this;
  }

  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const auto& f : fields_) k.push_back(f.key);
    return k;
  }
  std::string path_of(const std::string& key, const std::string& at) const { return at.empty() ? key : at + "." + key; }

  // Checks the map's keys (only this table's, suggesting the closest), then
  // reads each key given. `at` names the map in messages (default: the section).
  void read(const YamlReader& r, const YAML::Node& map, S& s, std::optional<std::string> at = std::nullopt,
            const std::vector<std::string>& other_keys = {}) const {
    const std::string where = at ? *at : name_;
    std::vector<std::string> allowed = keys();
    allowed.insert(allowed.end(), other_keys.begin(), other_keys.end());
    r.check_keys(map, where, allowed);
    for (const auto& f : fields_) {
      const YAML::Node n = f.required ? r.require(map, f.key, where) : map[f.key];
      if (n.IsDefined()) f.read(r, n, path_of(f.key, where), s);
    }
  }
  // "key: value" pairs of every key that has a value, joined by `sep`.
  std::string pairs(const S& s, const std::string& sep = ", ", const std::vector<std::string>& skip = {}) const {
    std::string out;
    for (const auto& f : fields_) {
      if (std::find(skip.begin(), skip.end(), f.key) != skip.end()) continue;
      if (const auto v = f.write(s)) out += (out.empty() ? "" : sep) + f.key + ": " + *v;
    }
    return out;
  }
  std::string flow(const S& s) const { return "{" + pairs(s) + "}"; }

 private:
  Field<S>& add(const char* key, std::string type, std::string unit, std::string allowed, const char* doc) {
    Field<S>& f = fields_.emplace_back();
    f.key = key;
    f.type = std::move(type);
    f.unit = std::move(unit);
    f.allowed = std::move(allowed);
    f.doc = doc;
    return f;
  }
  template <class A>
  static decltype(auto) ref(const A& access, S& s) {
    if constexpr (std::is_member_object_pointer_v<A>) return (s.*access);
    else return access(s);
  }
  // Writing reads through the same accessor; it never modifies.
  template <class A>
  static const auto& cref(const A& access, const S& s) {
    return ref(access, const_cast<S&>(s));
  }

  std::string name_, doc_;
  std::vector<Field<S>> fields_;
};

// The key reference of one section: a Markdown table (key, type, unit,
// default, allowed, meaning), or YAML lines with each key at a value and its
// unit, range and meaning as a comment.
struct KeyRow {
  std::string key, type, unit, value, allowed, doc;
  bool set = true;  // false: no value (a required key, or an optional left to its rule)
};
// `values`: the struct the values come from. As defaults (`as_defaults`), a
// required key shows "(required)"; otherwise each key shows its value.
template <class S>
std::vector<KeyRow> key_rows(const Section<S>& section, const S& values, bool as_defaults) {
  std::vector<KeyRow> rows;
  for (const auto& f : section.fields()) {
    const auto v = f.write(values);
    KeyRow k{f.key, f.type, f.unit, "", f.allowed, f.doc, true};
    if (as_defaults && f.required) k.value = "(required)";
    else if (v) k.value = *v;
    else k = {f.key, f.type, f.unit, f.default_rule, f.allowed, f.doc, false};
    rows.push_back(std::move(k));
  }
  return rows;
}
std::string markdown_table(const std::string& title, const std::string& doc, const std::vector<KeyRow>& rows);
// Lines "INDENT key: value   # unit, range; meaning" (a key without a value
// commented out); the first line's indent may carry a "- " for a list entry.
std::string annotated_yaml(const std::vector<KeyRow>& rows, const std::string& indent, const std::string& first_indent);

}  // namespace common
