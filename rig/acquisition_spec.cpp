#include "rig/acquisition_spec.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/units.hpp"

namespace rig {

AcquisitionSpec default_acquisition() {
  AcquisitionSpec a;
  PathSensors wall;
  wall.path.name = "wall";
  wall.path.wall = kTubeWall;
  wall.path.sign = +1.0;  // F_w,z: positive when the grains push the tube up
  wall.path.mount = {40.0, 0.05, 0.4};
  wall.resolution_kg = 0.001;
  PathSensors base;
  base.path.name = "base";
  base.path.wall = kBaseWall;
  base.path.sign = -1.0;  // the base is loaded downwards
  base.path.mount = {80.0, 0.05, 1.0};
  base.resolution_kg = 0.0023;
  a.paths = {wall, base};
  return a;
}

namespace {
using common::Range;
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

sensors::GaugeSpec gauge_spec(const PathSensors& ps) {
  sensors::GaugeSpec gs;
  gs.bridge = ps.bridge;
  gs.adc = ps.adc;
  gs.noise = ps.noise;
  gs.noise.sigma = ps.resolution_kg * common::kGravity / std::sqrt(static_cast<double>(ps.gauges));
  return gs;
}

const common::Section<AcquisitionSpec>& sensors_fields() {
  static const auto table = [] {
    common::Section<AcquisitionSpec> t("sensors", "The virtual acquisition: its rate, the unloaded pre-record and tare.");
    t.number("sample_rate", &AcquisitionSpec::sample_rate, common::positive("Hz"), "samples per second of every channel");
    t.integer("seed", &AcquisitionSpec::seed, 0, 1LL << 62, "the gauges' noise stream (an experiment's: its own seed)");
    t.integer("realization", &AcquisitionSpec::realization, 0, 1 << 30, "the realization's noise stream (an experiment's: set per run)");
    t.number("pre_record", &AcquisitionSpec::pre_record, common::non_negative("s"), "unloaded record before the DEM starts");
    t.number("tare", &AcquisitionSpec::tare, common::non_negative("s"), "averaged at the start and subtracted (within the pre-record)");
    t.choice("decimal_separator", &AcquisitionSpec::decimal_separator, std::vector<std::pair<std::string, char>>{{",", ','}, {".", '.'}},
             "of the LabVIEW file (a Finnish-locale PC writes a comma)");
    return t;
  }();
  return table;
}

const common::Section<PathSensors>& path_fields() {
  static const auto table = [] {
    common::Section<PathSensors> t("sensors.paths[]", "One load path (`sensors.paths`): a wall, its mount, its gauges. "
                                                      "A path on the base plate (wall: base) starts from the base's defaults, any other from the wall's.");
    t.text("name", [](PathSensors& p) -> std::string& { return p.path.name; }, "names its channels and files").required();
    t.text("wall", [](PathSensors& p) -> std::string& { return p.path.wall; }, "the DEM wall whose force it reads (tube, base)").required();
    t.choice("direction", [](PathSensors& p) -> double& { return p.path.sign; },
             std::vector<std::pair<std::string, double>>{{"up", 1.0}, {"down", -1.0}}, "up: load = F_z (the wall); down: load = -F_z (the base)");
    t.integer("gauges", &PathSensors::gauges, 1, 8, "strain gauges, each carrying an equal share of the load; the path's value is their sum");
    t.number("resolution", &PathSensors::resolution_kg, common::non_negative("kg"), "std of the tared unloaded signal, all gauges summed");
    t.number("natural_frequency", [](PathSensors& p) -> double& { return p.path.mount.natural_frequency; }, common::positive("Hz"),
             "the mount's ring");
    t.number("damping_ratio", [](PathSensors& p) -> double& { return p.path.mount.damping_ratio; }, Range{0.0, 1.0, false, true, ""},
             "the mount's ring's decay");
    t.number("effective_mass", [](PathSensors& p) -> double& { return p.path.mount.effective_mass; }, common::positive("kg"),
             "moving with the load path");
    return t;
  }();
  return table;
}

const common::Section<sensors::NoiseSpec>& noise_fields() {
  static const auto table = [] {
    using sensors::NoiseSpec;
    common::Section<NoiseSpec> t("sensors.paths[].noise", "Each gauge's noise spectrum (its level is the path's resolution), "
                                                          "as `rig calibrate` writes it.");
    t.number("white_share", &NoiseSpec::white_share, common::non_negative(""), "share of the variance that is white");
    t.number("pink_share", &NoiseSpec::pink_share, common::non_negative(""), "share that is 1/f");
    t.number("hum_share", &NoiseSpec::hum_share, common::non_negative(""), "share in the mains lines");
    t.number("mains_hz", &NoiseSpec::mains_hz, common::positive("Hz"), "the mains frequency");
    t.integer("harmonics", &NoiseSpec::harmonics, 0, 20, "mains lines (amplitudes 1, 1/2, 1/3 ...)");
    t.number("drift_per_second", &NoiseSpec::drift_per_second, Range{-kInf, kInf, true, true, "kg/s"}, "slow zero drift",
             common::kGravity);
    return t;
  }();
  return table;
}

const common::Section<StepWindow>& step_window_fields() {
  static const auto table = [] {
    common::Section<StepWindow> t("sensors.steps[]", "The lab's own step windows, in order (default: the protocol's).");
    t.number("start", &StepWindow::start, common::non_negative("s"), "the pour starts").required();
    t.number("average_from", &StepWindow::average_from, common::non_negative("s"), "the step's mean from here").required();
    t.number("end", &StepWindow::end, common::positive("s"), "to here").required();
    return t;
  }();
  return table;
}

const common::Section<LayerSpec>& layer_fields() {
  static const auto table = [] {
    common::Section<LayerSpec> t("sensors.layers", "The wall force by height (the paper's Fig. 6).");
    t.text("wall", &LayerSpec::wall, "the wall binned");
    t.number("thickness", &LayerSpec::thickness, common::positive("m"), "of each layer").required();
    t.integer("count", &LayerSpec::count, 1, 100000, "layers from the bottom").required();
    return t;
  }();
  return table;
}

namespace {

PathSensors read_path(const common::YamlReader& r, const YAML::Node& n, const std::string& q,
                      const std::vector<PathSensors>& defaults) {
  r.expect_map(n, q);
  // The base plate's path starts from the base's defaults (its mount, its resolution), any other from the wall's.
  const std::string wall = r.string(r.require(n, "wall", q), q + ".wall");
  PathSensors ps = wall == kBaseWall ? defaults[1] : defaults[0];
  path_fields().read(r, n, ps, q, {"noise"});
  if (n["noise"].IsDefined()) {
    const std::string qn = q + ".noise";
    r.expect_map(n["noise"], qn);
    noise_fields().read(r, n["noise"], ps.noise, qn);
    if (!(ps.noise.white_share + ps.noise.pink_share + ps.noise.hum_share > 0.0))
      r.fail(n["noise"], qn, "the shares must not all be zero");
  }
  return ps;
}

std::vector<StepWindow> read_steps(const common::YamlReader& r, const YAML::Node& node, const std::string& p) {
  std::vector<StepWindow> steps;
  r.expect_sequence(node, p);
  double previous_end = 0.0;
  for (std::size_t k = 0; k < node.size(); ++k) {
    const std::string q = p + "[" + std::to_string(k) + "]";
    StepWindow w;
    step_window_fields().read(r, node[k], w, q);
    if (!(w.start >= previous_end && w.average_from >= w.start && w.end > w.average_from))
      r.fail(node[k], q, "need previous end <= start <= average_from < end");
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
  sensors_fields().read(r, node, a, p, {"paths", "steps", "layers"});
  if (a.tare > a.pre_record) r.fail(node, p + ".tare", "the tare window must lie within the unloaded pre-record");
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
  if (node["steps"].IsDefined()) a.steps = read_steps(r, node["steps"], p + ".steps");
  if (node["layers"].IsDefined()) {
    r.expect_map(node["layers"], p + ".layers");
    layer_fields().read(r, node["layers"], a.layers);
  }
  return a;
}

std::string acquisition_yaml(const AcquisitionSpec& a) {
  std::string o = "sensors:\n  " + sensors_fields().pairs(a, "\n  ", {"seed", "realization"}) + "\n  paths:\n";
  for (const PathSensors& ps : a.paths)
    o += "    - {" + path_fields().pairs(ps) + ",\n       noise: " + noise_fields().flow(ps.noise) + "}\n";
  if (!a.steps.empty()) {
    o += "  steps:\n";
    for (const StepWindow& w : a.steps) o += "    - " + step_window_fields().flow(w) + "\n";
  }
  if (a.layers.thickness > 0) o += "  layers: " + layer_fields().flow(a.layers) + "\n";
  return o;
}

}  // namespace rig
