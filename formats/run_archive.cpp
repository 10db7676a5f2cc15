#include "formats/run_archive.hpp"

#include <H5Cpp.h>

#include "formats/acquisition_files.hpp"

namespace formats {

using rig::AcquisitionResult;
using rig::AcquisitionSpec;
using rig::PathChannels;
using rig::PathSensors;
using rig::RecordReader;
using rig::PathRecord;

namespace {

void text_attribute(H5::H5Object& obj, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, value.empty() ? 1 : value.size());
  type.setCset(H5T_CSET_UTF8);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value.empty() ? std::string(" ") : value);
}

void number_attribute(H5::H5Object& obj, const std::string& name, double value) {
  H5::Attribute a = obj.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_DOUBLE, &value);
}

// A 1-d dataset of n values in compressed chunks, written afterwards block by block.
H5::DataSet chunked_dataset(H5::Group& g, const std::string& name, hsize_t n, const H5::PredType& type) {
  H5::DSetCreatPropList props;
  if (n > 0) {
    const hsize_t chunk = std::min<hsize_t>(n, 16384);
    props.setChunk(1, &chunk);
    props.setDeflate(4);
  }
  return g.createDataSet(name, type, H5::DataSpace(1, &n), props);
}

// One H5MD-style time series: value[n] with a unit, fixed step and time.
H5::DataSet series(H5::Group& parent, const std::string& name, hsize_t n, const H5::PredType& type, const char* unit,
                   double sample_period) {
  H5::Group g = parent.createGroup(name);
  H5::DataSet d = chunked_dataset(g, "value", n, type);
  text_attribute(d, "unit", unit);
  const int one = 1;
  H5::DataSet step = g.createDataSet("step", H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR));
  step.write(&one, H5::PredType::NATIVE_INT);
  H5::DataSet time = g.createDataSet("time", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
  time.write(&sample_period, H5::PredType::NATIVE_DOUBLE);
  text_attribute(time, "unit", "s");
  return d;
}

// Rows [first, first + count) of a 1-d dataset.
void write_rows(H5::DataSet& d, const void* data, const H5::PredType& type, hsize_t first, hsize_t count) {
  if (count == 0) return;
  H5::DataSpace file = d.getSpace();
  file.selectHyperslab(H5S_SELECT_SET, &count, &first);
  H5::DataSpace mem(1, &count);
  d.write(data, type, mem, file);
}

}  // namespace

void vector_dataset(H5::Group& g, const std::string& name, const std::vector<double>& v, const char* unit) {
  const hsize_t n = v.size();
  H5::DataSet d = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n));
  if (n > 0) d.write(v.data(), H5::PredType::NATIVE_DOUBLE);
  text_attribute(d, "unit", unit);
}

namespace {

// H5MD's header: the format's version and who wrote the file.
void write_h5md_header(H5::H5File& file) {
  H5::Group h5md = file.createGroup("h5md");
  const int version[2] = {1, 1};
  const hsize_t two = 2;
  H5::Attribute v = h5md.createAttribute("version", H5::PredType::NATIVE_INT, H5::DataSpace(1, &two));
  v.write(H5::PredType::NATIVE_INT, version);
  H5::Group author = h5md.createGroup("author");
  text_attribute(author, "name", "rig emulator user");
  H5::Group creator = h5md.createGroup("creator");
  text_attribute(creator, "name", "rig (granular-column rig emulator)");
  text_attribute(creator, "version", "0.1.0");
}

// What made the record: the scene and every sensor setting.
void write_parameters(H5::H5File& file, const AcquisitionSpec& spec, const std::string& scene_text, double dem_timestep) {
  H5::Group p = file.createGroup("parameters");
  text_attribute(p, "scene", scene_text);
  number_attribute(p, "sample_rate", spec.sample_rate);
  number_attribute(p, "dem_timestep", dem_timestep);
  number_attribute(p, "seed", static_cast<double>(spec.seed));
  number_attribute(p, "realization", static_cast<double>(spec.realization));
  number_attribute(p, "pre_record", spec.pre_record);
  number_attribute(p, "tare", spec.tare);
  number_attribute(p, "filter_passband_fraction", spec.filter.passband);
  number_attribute(p, "filter_stopband_fraction", spec.filter.stopband);
  number_attribute(p, "filter_attenuation_db", spec.filter.attenuation_db);
  for (const PathSensors& ps : spec.paths) {
    H5::Group g = p.createGroup(ps.path.name);
    text_attribute(g, "wall", ps.path.wall);
    number_attribute(g, "sign", ps.path.sign);
    number_attribute(g, "resolution_kg", ps.resolution_kg);
    number_attribute(g, "natural_frequency_hz", ps.path.mount.natural_frequency);
    number_attribute(g, "damping_ratio", ps.path.mount.damping_ratio);
    number_attribute(g, "effective_mass_kg", ps.path.mount.effective_mass);
    number_attribute(g, "strain_per_newton", ps.bridge.strain_per_newton);
    number_attribute(g, "gauge_factor", ps.bridge.gauge_factor);
    number_attribute(g, "excitation_v", ps.bridge.excitation);
    number_attribute(g, "adc_bits", ps.adc.bits);
    number_attribute(g, "adc_range_v", ps.adc.range);
  }
}

// Per path, as series of the sample period: truth, mount, each gauge's value
// and ADC code, the lab's value; written block by block from the record.
void write_series(H5::Group& obs, const AcquisitionSpec& spec, const AcquisitionResult& result) {
  const double period = 1.0 / spec.sample_rate;
  const hsize_t n = result.rows;
  // Per path: truth, mount, each gauge's value and code, lab.
  std::vector<std::vector<H5::DataSet>> sets;
  for (const PathChannels& r : result.paths) {
    H5::Group g = obs.createGroup(r.name);
    std::vector<H5::DataSet> d;
    d.push_back(series(g, "truth", n, H5::PredType::NATIVE_DOUBLE, "N", period));
    d.push_back(series(g, "mount", n, H5::PredType::NATIVE_DOUBLE, "N", period));
    for (std::size_t k = 0; k < r.gauges.size(); ++k) {
      const std::string name = "gauge_" + std::to_string(k + 1);
      d.push_back(series(g, name, n, H5::PredType::NATIVE_DOUBLE, "kg", period));
      H5::Group gg = g.openGroup(name);
      d.push_back(chunked_dataset(gg, "adc_code", n, H5::PredType::NATIVE_INT32));
      number_attribute(gg, "clipped", static_cast<double>(r.gauges[k].clipped));
      number_attribute(gg, "tare_kg", r.gauges[k].tare_kg);
    }
    d.push_back(series(g, "lab", n, H5::PredType::NATIVE_DOUBLE, "kg", period));
    sets.push_back(std::move(d));
  }
  {
    RecordReader reader(result, 16384);
    std::vector<PathRecord> block;
    while (reader.next(block)) {
      const hsize_t first = reader.first_row(), m = block[0].truth_n.size();
      for (std::size_t q = 0; q < block.size(); ++q) {
        const PathRecord& r = block[q];
        std::vector<H5::DataSet>& d = sets[q];
        write_rows(d[0], r.truth_n.data(), H5::PredType::NATIVE_DOUBLE, first, m);
        write_rows(d[1], r.mount_n.data(), H5::PredType::NATIVE_DOUBLE, first, m);
        for (std::size_t k = 0; k < r.gauges.size(); ++k) {
          write_rows(d[2 + 2 * k], r.gauges[k].value.data(), H5::PredType::NATIVE_DOUBLE, first, m);
          write_rows(d[3 + 2 * k], r.gauges[k].code.data(), H5::PredType::NATIVE_INT32, first, m);
        }
        write_rows(d.back(), r.value_kg.data(), H5::PredType::NATIVE_DOUBLE, first, m);
      }
    }
  }
}

// The steps' windows, their means per path and the layers' forces.
void write_steps(H5::Group& obs, const AcquisitionSpec& spec, const AcquisitionResult& result) {
  if (result.steps.empty()) return;
  const std::vector<PathChannels>& records = result.paths;
  H5::Group st = obs.createGroup("steps");
  std::vector<double> start, from, end;
  for (const auto& s : result.steps) {
    start.push_back(s.window.start);
    from.push_back(s.window.average_from);
    end.push_back(s.window.end);
  }
  vector_dataset(st, "start", start, "s");
  vector_dataset(st, "average_from", from, "s");
  vector_dataset(st, "end", end, "s");
  for (std::size_t k = 0; k < records.size(); ++k) {
    std::vector<double> m, sd, tr;
    for (const auto& s : result.steps) {
      m.push_back(s.lab_mean_kg[k]);
      sd.push_back(s.lab_sd_kg[k]);
      tr.push_back(s.truth_mean_kg[k]);
    }
    vector_dataset(st, records[k].name + "_lab_mean", m, "kg");
    vector_dataset(st, records[k].name + "_lab_sd", sd, "kg");
    vector_dataset(st, records[k].name + "_truth_mean", tr, "kg");
  }
  const std::size_t layers = result.steps[0].layer_z_force.size();
  if (layers > 0) {
    const hsize_t dims[2] = {result.steps.size(), layers};
    std::vector<double> z, radial;
    for (const auto& s : result.steps) {
      for (std::size_t q = 0; q < layers; ++q) {
        z.push_back(q < s.layer_z_force.size() ? s.layer_z_force[q] : 0.0);
        radial.push_back(q < s.layer_normal_force.size() ? s.layer_normal_force[q] : 0.0);
      }
    }
    H5::DataSet dz = st.createDataSet("layer_z_force", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims));
    dz.write(z.data(), H5::PredType::NATIVE_DOUBLE);
    text_attribute(dz, "unit", "N");
    number_attribute(dz, "layer_thickness", spec.layers.thickness);
    H5::DataSet dr = st.createDataSet("layer_radial_force", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims));
    dr.write(radial.data(), H5::PredType::NATIVE_DOUBLE);
    text_attribute(dr, "unit", "N");
    number_attribute(dr, "layer_thickness", spec.layers.thickness);
  }
}

}  // namespace

void write_run_archive(const std::string& path, const AcquisitionSpec& spec, const AcquisitionResult& result,
                       const std::string& scene_text, double dem_timestep) {
  H5::Exception::dontPrint();
  H5::H5File file(path, H5F_ACC_TRUNC);
  write_h5md_header(file);
  write_parameters(file, spec, scene_text, dem_timestep);
  H5::Group obs = file.createGroup("observables");
  write_series(obs, spec, result);
  write_steps(obs, spec, result);
}

void write_run_files(const std::string& dir, const rig::AcquisitionSpec& spec, const rig::AcquisitionResult& result,
                     const std::string& input_text, double dem_timestep) {
  write_acquisition_files(dir, spec, result);
  write_run_archive(dir + "/run.h5", spec, result, input_text, dem_timestep);
}

}  // namespace formats
