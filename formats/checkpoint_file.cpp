#include "formats/checkpoint_file.hpp"

#include <H5Cpp.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace formats {

namespace {

void text_attr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, value.empty() ? 1 : value.size());
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value.empty() ? std::string(" ") : value);
}

std::string read_text_attr(const H5::H5Object& obj, const std::string& name) {
  H5::Attribute a = obj.openAttribute(name);
  H5::StrType type = a.getStrType();
  std::string v;
  a.read(type, v);
  return v;
}

const H5::PredType& h5_type(const std::string& t) {
  if (t == "f8") return H5::PredType::NATIVE_DOUBLE;
  if (t == "i4") return H5::PredType::NATIVE_INT32;
  if (t == "i8") return H5::PredType::NATIVE_INT64;
  return H5::PredType::NATIVE_UCHAR;
}

// Elements as stored: typed arrays by element, bytes for the rest.
hsize_t stored_count(const common::StateArchive::Entry& e) {
  return (e.type == "f8" || e.type == "i4" || e.type == "i8") ? e.count : e.count * e.element_size;
}

// The group holding `name` (creating the path's groups as needed) and the leaf.
H5::Group parent_group(const H5::Group& root, const std::string& name, std::string& leaf, bool create) {
  std::vector<H5::Group> chain{root};  // H5::Group has no usable assignment
  std::size_t start = 0;
  for (std::size_t slash; (slash = name.find('/', start)) != std::string::npos; start = slash + 1) {
    const std::string part = name.substr(start, slash - start);
    if (part.empty()) continue;
    if (create && !chain.back().nameExists(part)) chain.push_back(chain.back().createGroup(part));
    else chain.push_back(chain.back().openGroup(part));
  }
  leaf = name.substr(start);
  return chain.back();
}

}  // namespace

void write_checkpoint(const std::string& path, const common::StateArchive& state,
                      const std::map<std::string, std::string>& attributes) {
  const std::string tmp = path + ".partial";
  H5::Exception::dontPrint();
  try {
    H5::H5File file(tmp, H5F_ACC_TRUNC);
    for (const auto& [k, v] : attributes) text_attr(file, k, v);
    H5::Group root = file.createGroup("state");
    std::string manifest;
    for (const auto& [name, e] : state.entries()) {
      std::string leaf;
      H5::Group g = parent_group(root, name, leaf, true);
      const hsize_t n = stored_count(e);
      H5::DataSpace space(1, &n);
      H5::DSetCreatPropList props;
      if (n > 4096) {
        const hsize_t chunk = std::min<hsize_t>(n, 1 << 16);
        props.setChunk(1, &chunk);
        props.setDeflate(1);
      }
      H5::DataSet d = g.createDataSet(leaf, h5_type(e.type), space, props);
      if (n > 0) d.write(e.data(), h5_type(e.type));
      text_attr(d, "type", e.type);
      text_attr(d, "element_size", std::to_string(e.element_size));
      manifest += name + "\n";
    }
    text_attr(root, "manifest", manifest);
    file.close();
  } catch (const H5::Exception& ex) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write the checkpoint " + path + ": " + ex.getDetailMsg());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write the checkpoint " + path + ": " + ec.message());
}

common::StateArchive read_checkpoint(const std::string& path, std::map<std::string, std::string>* attributes) {
  H5::Exception::dontPrint();
  common::StateArchive state;
  std::string current;
  try {
    if (!H5::H5File::isHdf5(path)) throw std::runtime_error(path + ": not an HDF5 checkpoint");
    H5::H5File file(path, H5F_ACC_RDONLY);
    if (attributes) {
      for (int k = 0; k < file.getNumAttrs(); ++k) {
        H5::Attribute a = file.openAttribute(static_cast<unsigned>(k));
        (*attributes)[a.getName()] = read_text_attr(file, a.getName());
      }
    }
    H5::Group root = file.openGroup("state");
    std::istringstream manifest(read_text_attr(root, "manifest"));
    for (std::string name; std::getline(manifest, name);) {
      if (name.empty()) continue;
      current = name;
      std::string leaf;
      H5::Group g = parent_group(root, name, leaf, false);
      H5::DataSet d = g.openDataSet(leaf);
      common::StateArchive::Entry e;
      e.type = read_text_attr(d, "type");
      e.element_size = std::stoul(read_text_attr(d, "element_size"));
      H5::DataSpace space = d.getSpace();
      if (space.getSimpleExtentNdims() != 1) throw std::runtime_error("not one-dimensional");
      hsize_t n = 0;
      space.getSimpleExtentDims(&n);
      const bool typed = e.type == "f8" || e.type == "i4" || e.type == "i8";
      if (e.element_size == 0 || e.element_size > (1u << 20) || (typed && e.element_size != h5_type(e.type).getSize()))
        throw std::runtime_error("bad element size");
      e.count = typed ? n : n / e.element_size;
      if (!typed && n % e.element_size) throw std::runtime_error("length is not a whole number of elements");
      e.bytes.resize(e.count * e.element_size);
      if (n > 0) d.read(e.bytes.data(), h5_type(e.type));
      state.entries()[name] = std::move(e);
    }
  } catch (const H5::Exception& ex) {
    throw std::runtime_error(path + ": unreadable checkpoint" + (current.empty() ? "" : " (entry " + current + ")") + ": " +
                             ex.getDetailMsg());
  } catch (const std::logic_error& ex) {
    throw std::runtime_error(path + ": unreadable checkpoint" + (current.empty() ? "" : " (entry " + current + ")") + ": " +
                             ex.what());
  } catch (const std::runtime_error& ex) {
    throw std::runtime_error(path + ": unreadable checkpoint" + (current.empty() ? "" : " (entry " + current + ")") + ": " +
                             ex.what());
  }
  return state;
}

}  // namespace formats
