// A named collection of arrays holding the complete state of a run (DEM core,
// rig, protocol), so that a restarted run continues bit for bit. It knows no
// file format: formats/checkpoint_file writes it as HDF5 (arrays of doubles as
// float64 datasets h5py reads directly; everything else as typed bytes).
#pragma once
#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace common {

class StateArchive {
 public:
  struct Entry {
    // "f8" (double), "i4", "i8", "u1" (char), or "raw" (any other trivially
    // copyable type, e.g. a struct); `count` elements of `element_size` bytes.
    std::string type;
    std::size_t count = 0, element_size = 0;
    std::vector<unsigned char> bytes;
    const unsigned char* view = nullptr;  // put_view(): the caller's array (bytes then empty)
    const unsigned char* data() const { return view ? view : bytes.data(); }
  };

  template <class T>
  void put(const std::string& name, const std::vector<T>& v) {
    Entry& e = describe<T>(name, v.size());
    e.bytes.resize(v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(e.bytes.data(), v.data(), e.bytes.size());
  }
  // put() without the copy, for a long record written to a checkpoint at once:
  // `v` must stay alive and unchanged while the archive is used.
  template <class T>
  void put_view(const std::string& name, const std::vector<T>& v) {
    Entry& e = describe<T>(name, v.size());
    e.bytes.clear();
    e.view = reinterpret_cast<const unsigned char*>(v.data());
  }
  template <class T>
  void put_value(const std::string& name, const T& x) {
    Entry& e = describe<T>(name, 1);
    e.bytes.resize(sizeof(T));
    std::memcpy(e.bytes.data(), static_cast<const void*>(&x), sizeof(T));
  }

  template <class T>
  void get(const std::string& name, std::vector<T>& v) const {
    static_assert(std::is_trivially_copyable_v<T>);
    const Entry& e = entry(name);
    if (e.element_size != sizeof(T) || e.type != type_of<T>())
      throw std::runtime_error("checkpoint: '" + name + "' has the wrong type (" + e.type + ")");
    v.resize(e.count);
    if (e.count) std::memcpy(v.data(), e.data(), e.count * sizeof(T));
  }
  template <class T>
  void get_value(const std::string& name, T& x) const {
    static_assert(std::is_trivially_copyable_v<T>);
    const Entry& e = entry(name);
    if (e.element_size != sizeof(T) || e.type != type_of<T>() || e.count != 1)
      throw std::runtime_error("checkpoint: '" + name + "' is not a single value of the expected type");
    std::memcpy(static_cast<void*>(&x), e.data(), sizeof(T));
  }
  template <class T>
  T get_value(const std::string& name) const {
    T x{};
    get_value(name, x);
    return x;
  }

  bool has(const std::string& name) const { return entries_.count(name) != 0; }
  const Entry& entry(const std::string& name) const {
    auto it = entries_.find(name);
    if (it == entries_.end()) throw std::runtime_error("checkpoint: '" + name + "' is missing");
    return it->second;
  }
  const std::map<std::string, Entry>& entries() const { return entries_; }
  std::map<std::string, Entry>& entries() { return entries_; }

 private:
  // The entry `name`, typed for `count` elements of T, holding no data yet.
  template <class T>
  Entry& describe(const std::string& name, std::size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    Entry& e = entries_[name];
    e.type = type_of<T>();
    e.count = count;
    e.element_size = sizeof(T);
    e.view = nullptr;
    return e;
  }
  template <class T>
  static std::string type_of() {
    if constexpr (std::is_same_v<T, double>) return "f8";
    else if constexpr (std::is_same_v<T, std::int32_t>) return "i4";
    else if constexpr (std::is_same_v<T, std::int64_t>) return "i8";
    else if constexpr (std::is_same_v<T, char> || std::is_same_v<T, unsigned char>) return "u1";
    else return "raw";
  }
  std::map<std::string, Entry> entries_;
};

}  // namespace common
