#include "rig/acquisition_spec.hpp"

#include <string>
#include <vector>

#include "common/units.hpp"

namespace rig {

AcquisitionSpec default_acquisition() {
  AcquisitionSpec a;
  PathSensors wall;
  wall.path.name = "wall";
  wall.path.wall = "tube";
  wall.path.sign = +1.0;  // F_w,z: positive when the grains push the tube up
  wall.path.mount = {40.0, 0.05, 0.4};
  wall.resolution_kg = 0.001;
  PathSensors base;
  base.path.name = "base";
  base.path.wall = "base";
  base.path.sign = -1.0;  // the base is loaded downwards
  base.path.mount = {80.0, 0.05, 1.0};
  base.resolution_kg = 0.0023;
  a.paths = {wall, base};
  return a;
}

namespace {

// A path's `noise:`: the spectrum of each gauge's noise (its level is the
// path's `resolution`), as rig calibrate writes it.
void read_noise(const common::YamlReader& r, const YAML::Node& z, const std::string& qn, sensors::NoiseSpec& ns) {
  r.expect_map(z, qn);
  r.check_keys(z, qn, {"white_share", "pink_share", "hum_share", "mains_hz", "harmonics", "drift_per_second"});
  ns.white_share = r.number(z, "white_share", qn, common::non_negative(""), ns.white_share);
  ns.pink_share = r.number(z, "pink_share", qn, common::non_negative(""), ns.pink_share);
  ns.hum_share = r.number(z, "hum_share", qn, common::non_negative(""), ns.hum_share);
  if (!(ns.white_share + ns.pink_share + ns.hum_share > 0.0)) r.fail(z, qn, "the shares must not all be zero");
  ns.mains_hz = r.number(z, "mains_hz", qn, common::positive("Hz"), ns.mains_hz);
  if (z["harmonics"].IsDefined()) ns.harmonics = static_cast<int>(r.integer(z["harmonics"], qn + ".harmonics", 0, 20));
  // Given in kg/s of mass-force per gauge; the chain works in N.
  common::Range any;
  any.unit = "kg/s";
  ns.drift_per_second =
      common::kGravity * r.number(z, "drift_per_second", qn, any, ns.drift_per_second / common::kGravity);
}

// One entry of `paths:`; `defaults` are the wall and base paths.
PathSensors read_path(const common::YamlReader& r, const YAML::Node& n, const std::string& q,
                      const std::vector<PathSensors>& defaults) {
  r.check_keys(n, q, {"name", "wall", "direction", "resolution", "natural_frequency", "damping_ratio",
                      "effective_mass", "noise"});
  const std::string name = r.string(r.require(n, "name", q), q + ".name");
  PathSensors ps = name == "base" ? defaults[1] : defaults[0];
  ps.path.name = name;
  ps.path.wall = r.string(r.require(n, "wall", q), q + ".wall");
  if (n["direction"].IsDefined()) {
    const std::string d = r.string(n["direction"], q + ".direction");
    if (d != "up" && d != "down") r.fail(n["direction"], q + ".direction", "allowed: up (load = F_z) or down (load = -F_z)");
    ps.path.sign = d == "up" ? 1.0 : -1.0;
  }
  ps.resolution_kg = r.number(n, "resolution", q, common::non_negative("kg"), ps.resolution_kg);
  ps.path.mount.natural_frequency = r.number(n, "natural_frequency", q, common::positive("Hz"), ps.path.mount.natural_frequency);
  common::Range zeta;
  zeta.lo = 0.0; zeta.lo_open = false; zeta.hi = 1.0; zeta.hi_open = true; zeta.unit = "";
  ps.path.mount.damping_ratio = r.number(n, "damping_ratio", q, zeta, ps.path.mount.damping_ratio);
  ps.path.mount.effective_mass = r.number(n, "effective_mass", q, common::positive("kg"), ps.path.mount.effective_mass);
  if (n["noise"].IsDefined()) read_noise(r, n["noise"], q + ".noise", ps.noise);
  return ps;
}

// `steps:`: the lab's step windows, in order.
std::vector<StepWindow> read_steps(const common::YamlReader& r, const YAML::Node& node, const std::string& p) {
  std::vector<StepWindow> steps;
  r.expect_sequence(node["steps"], p + ".steps");
  double previous_end = 0.0;
  for (std::size_t k = 0; k < node["steps"].size(); ++k) {
    const YAML::Node n = node["steps"][k];
    const std::string q = p + ".steps[" + std::to_string(k) + "]";
    r.check_keys(n, q, {"start", "average_from", "end"});
    StepWindow w;
    w.start = r.number(r.require(n, "start", q), q + ".start", common::non_negative("s"));
    w.average_from = r.number(r.require(n, "average_from", q), q + ".average_from", common::non_negative("s"));
    w.end = r.number(r.require(n, "end", q), q + ".end", common::positive("s"));
    if (!(w.start >= previous_end && w.average_from >= w.start && w.end > w.average_from))
      r.fail(n, q, "need previous end <= start <= average_from < end");
    previous_end = w.end;
    steps.push_back(w);
  }
  return steps;
}

}  // namespace

AcquisitionSpec read_acquisition(const common::YamlReader& r, const YAML::Node& node) {
  AcquisitionSpec a = default_acquisition();
  if (!node.IsDefined()) return a;
  const std::string p = "sensors";
  r.check_keys(node, p, {"sample_rate", "seed", "realization", "pre_record", "tare", "decimal_separator", "paths",
                         "steps", "layers"});
  a.sample_rate = r.number(node, "sample_rate", p, common::positive("Hz"), a.sample_rate);
  if (node["seed"].IsDefined()) a.seed = static_cast<std::uint64_t>(r.integer(node["seed"], p + ".seed", 0, 1LL << 62));
  if (node["realization"].IsDefined())
    a.realization = static_cast<std::uint64_t>(r.integer(node["realization"], p + ".realization", 0, 1 << 30));
  a.pre_record = r.number(node, "pre_record", p, common::non_negative("s"), a.pre_record);
  a.tare = r.number(node, "tare", p, common::non_negative("s"), a.tare);
  if (a.tare > a.pre_record) r.fail(node, p + ".tare", "the tare window must lie within the unloaded pre-record");
  if (node["decimal_separator"].IsDefined()) {
    const std::string d = r.string(node["decimal_separator"], p + ".decimal_separator");
    if (d != "," && d != ".") r.fail(node["decimal_separator"], p + ".decimal_separator", "allowed: ',' or '.'");
    a.decimal_separator = d[0];
  }
  if (node["paths"].IsDefined()) {
    r.expect_sequence(node["paths"], p + ".paths");
    std::vector<PathSensors> paths;
    for (std::size_t k = 0; k < node["paths"].size(); ++k) {
      const YAML::Node n = node["paths"][k];
      const std::string q = p + ".paths[" + std::to_string(k) + "]";
      const PathSensors ps = read_path(r, n, q, a.paths);
      const std::string& name = ps.path.name;
      for (const PathSensors& other : paths)
        if (other.path.name == ps.path.name) r.fail(n["name"], q + ".name", "'" + name + "' names another load path too; each needs its own name");
      if (name.empty() || name.find_first_of("/\\") != std::string::npos)
        r.fail(n["name"], q + ".name", "a load path's name must be non-empty and without '/' or '\\' (it names files and HDF5 groups)");
      paths.push_back(ps);
    }
    a.paths = paths;
  }
  if (node["steps"].IsDefined()) a.steps = read_steps(r, node, p);
  if (node["layers"].IsDefined()) {
    const YAML::Node n = node["layers"];
    const std::string q = p + ".layers";
    r.check_keys(n, q, {"wall", "thickness", "count"});
    if (n["wall"].IsDefined()) a.layers.wall = r.string(n["wall"], q + ".wall");
    a.layers.thickness = r.number(r.require(n, "thickness", q), q + ".thickness", common::positive("m"));
    a.layers.count = static_cast<int>(r.integer(r.require(n, "count", q), q + ".count", 1, 100000));
  }
  return a;
}

}  // namespace rig
