#include "protocols/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/units.hpp"
#include "common/yaml_reader.hpp"
#include "sensors/strain_gauge.hpp"
#include "sim/scene.hpp"
#include "sim/scene_sections.hpp"

namespace protocols {

namespace {


void apply_override(YAML::Node root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw common::InputError("--set " + assignment + ": expected key.path=value");
  const std::string path = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  if (value.find_first_not_of(" \t") == std::string::npos)
    throw common::InputError("--set " + assignment + ": no value (" + path + "=~ restores the default)");
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) keys.push_back(k);
  YAML::Node node = root;
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    if (!node[keys[i]].IsDefined()) node[keys[i]] = YAML::Node(YAML::NodeType::Map);
    node.reset(node[keys[i]]);
    if (!node.IsMap()) throw common::InputError("--set " + assignment + ": '" + keys[i] + "' is not a section");
  }
  YAML::Node v;
  try {
    v = YAML::Load(value);
  } catch (const YAML::Exception&) {
    throw common::InputError("--set " + assignment + ": the value is not valid YAML");
  }
  if (v.IsNull()) node.remove(keys.back());  // key=~ : back to the default
  else node[keys.back()] = v;
}

}  // namespace


double Experiment::step_mass() const {
  return protocol.step_mass ? *protocol.step_mass : 0.050 * std::pow(tube.tube_diameter / 0.052, 2);
}
double Experiment::flux() const { return protocol.flux ? *protocol.flux : beverloo_flux(hopper, particle_diameter); }
int Experiment::step_count() const {
  if (protocol.loaded_mass) return static_cast<int>(std::ceil(*protocol.loaded_mass / step_mass() - 1e-9));
  return protocol.steps;
}
int Experiment::grains_per_step() const { return std::max(1, static_cast<int>(std::llround(step_mass() / particle_mass()))); }

std::string Experiment::short_pour_note(int poured) const {
  const int planned = grains_per_step();
  if (poured >= kShortPourShare * planned) return "";
  char buf[240];
  std::snprintf(buf, sizeof buf,
                "only %d of %d grains poured (%.0f %% of the step mass): the release region had no room for the rest before "
                "the step ended (the heap under it reached it: release higher, or over a wider region, hopper.release_radius)",
                poured, planned, 100.0 * poured / planned);
  return buf;
}

double Experiment::particle_mass() const {
  const int m = materials.find(particle_material);
  const double r = 0.5 * particle_diameter;
  return materials.material(m).density * 4.0 / 3.0 * M_PI * r * r * r;
}


bool has_top_level_key(const std::string& text, const char* key) {
  try {
    const YAML::Node n = YAML::Load(text);
    return n.IsMap() && n[key].IsDefined();
  } catch (const YAML::Exception&) {
    return false;
  }
}

bool is_experiment(const std::string& text) { return has_top_level_key(text, "protocol"); }

namespace {

// A limit that depends on another section, checked once the tables have read.
void check_within(const common::YamlReader& r, const YAML::Node& map, const char* key, const std::string& path,
                  const common::Range& range) {
  if (map.IsDefined() && map[key].IsDefined()) r.number(map[key], path, range);
}

common::Range below(double hi, bool closed, const char* unit) { return common::Range{0.0, hi, true, !closed, unit}; }

void read_tube(const common::YamlReader& r, const YAML::Node& root, Experiment& e, const std::function<void(const YAML::Node&, const std::string&)>& material) {
  const YAML::Node tube = r.require(root, "tube", "");
  rig::tube_fields().read(r, tube, e.tube);
  if (tube["material"].IsDefined()) material(tube["material"], "tube.material");
  if (root["base"].IsDefined()) {
    rig::base_fields().read(r, root["base"], e.tube);
    if (root["base"]["material"].IsDefined()) material(root["base"]["material"], "base.material");
  }
}

void read_particles(const common::YamlReader& r, const YAML::Node& root, Experiment& e,
                    const std::function<void(const YAML::Node&, const std::string&)>& material) {
  const YAML::Node parts = r.require(root, "particles", "");
  particle_fields().read(r, parts, e);
  check_within(r, parts, "diameter", "particles.diameter", below(e.tube.tube_diameter, false, "m (below the tube diameter)"));
  common::Range sd{0.0, 0.25 * e.particle_diameter, false, true, "m (below a quarter of the diameter)"};
  check_within(r, parts, "diameter_sd", "particles.diameter_sd", sd);
  if (parts["material"].IsDefined()) material(parts["material"], "particles.material");
  for (const std::string& wall_mat : {e.tube.tube_material, e.tube.base_material})
    if (!e.materials.has_pair(e.materials.find(e.particle_material), e.materials.find(wall_mat)))
      r.fail(root["interactions"], "interactions", "no interaction between '" + e.particle_material + "' and '" + wall_mat + "'");
  if (!e.materials.has_pair(e.materials.find(e.particle_material), e.materials.find(e.particle_material)))
    r.fail(root["interactions"], "interactions", "no interaction between '" + e.particle_material + "' grains");
}

// The tube's roughness (or an explicit wall friction) sets the particle-wall
// friction on the tube's surface only: a material of its own with the tube's
// elastic properties and pairs, so a base of the same material keeps its friction.
void add_tube_surface(Experiment& e) {
  if (e.tube.roughness == rig::Roughness::Smooth && !e.tube.wall_friction) return;
  const int a = e.materials.find(e.particle_material), b = e.materials.find(e.tube.tube_material);
  sim::Material surface = e.materials.material(b);
  surface.name = e.tube.tube_material + " tube surface";
  const int s = e.materials.add_material(surface);
  for (int m = 0; m < s; ++m)
    if (e.materials.has_pair(m, b)) {
      sim::PairInteraction same;
      same.friction = e.materials.pair(m, b).friction;
      same.restitution = e.materials.pair(m, b).restitution;
      same.rolling_friction = e.materials.pair(m, b).rolling_friction;
      e.materials.set_interaction(m, s, same);
    }
  sim::PairInteraction pi;
  pi.friction = e.tube.wall_friction_value();
  pi.restitution = e.materials.pair(a, b).restitution;
  pi.rolling_friction = e.materials.pair(a, b).rolling_friction;
  e.materials.set_interaction(a, s, pi);
  e.tube.surface_material = surface.name;
}

void read_hopper(const common::YamlReader& r, const YAML::Node& root, Experiment& e) {
  const YAML::Node h = root["hopper"];
  if (h.IsDefined()) {
    hopper_fields().read(r, h, e.hopper);
    check_within(r, h, "outlet_diameter", "hopper.outlet_diameter", below(e.tube.tube_diameter, false, "m (inside the tube)"));
    // Each kind's own keys (the other kind's may stay at their defaults).
    const HopperSpec plain;
    const bool conical = e.hopper.kind == HopperSpec::Kind::Conical;
    const std::vector<std::pair<const char*, bool>> foreign =
        conical ? std::vector<std::pair<const char*, bool>>{{"release_radius", e.hopper.release_radius != plain.release_radius},
                                                            {"exit_velocity", e.hopper.exit_velocity != plain.exit_velocity}}
                : std::vector<std::pair<const char*, bool>>{{"spread_angle", e.hopper.spread_angle != plain.spread_angle}};
    for (const auto& [key, set] : foreign)
      if (set)
        r.fail(h[key], std::string("hopper.") + key,
               conical ? "a conical hopper's release region and exit velocity follow from its outlet and flux (kind: point sets them)"
                       : "only a conical hopper (kind: conical) has a spreading stream");
  }
  const bool conical = e.hopper.kind == HopperSpec::Kind::Conical;
  const double release_radius = conical ? 0.5 * std::max(0.0, e.hopper.outlet_diameter - e.hopper.beverloo_k * e.particle_diameter)
                                        : (e.hopper.release_radius > 0 ? e.hopper.release_radius : 0.5 * e.hopper.outlet_diameter);
  if (release_radius > 0.5 * e.tube.tube_diameter - 0.5 * e.particle_diameter)
    r.fail(h, conical ? "hopper.outlet_diameter" : "hopper.release_radius", "the release region must fit inside the tube");
}

void read_protocol(const common::YamlReader& r, const YAML::Node& root, Experiment& e) {
  const YAML::Node p = r.require(root, "protocol", "");
  protocol_fields().read(r, p, e.protocol);
  check_within(r, p, "averaging_window", "protocol.averaging_window",
               below(e.protocol.waiting_time, true, "s (within the waiting time)"));
  check_within(r, p, "release_height", "protocol.release_height", below(e.tube.gap + e.tube.tube_length, true, "m (within the tube)"));
  if (!e.protocol.flux && !(e.flux() > 0))
    r.fail(root["hopper"], "hopper.outlet_diameter", "the outlet is too small for the grains: Beverloo gives no flow");
  // A step mass (and the whole fill) must fit into the tube at a loose packing of 0.55.
  const double area = M_PI * 0.25 * e.tube.tube_diameter * e.tube.tube_diameter;
  const double density = e.materials.material(e.materials.find(e.particle_material)).density;
  const double capacity = 0.55 * density * area * (e.protocol.release_height - e.particle_diameter);
  if (e.step_mass() * e.step_count() > capacity) {
    std::ostringstream os;
    os << "the fill (" << e.step_count() << " steps of " << e.step_mass() << " kg) cannot fit below the release height: at most "
       << capacity << " kg";
    r.fail(p, "protocol.step_mass", os.str());
  }
  if (e.step_mass() < e.particle_mass())
    r.fail(p, "protocol.step_mass", "a step must pour at least one grain (" + std::to_string(e.particle_mass()) + " kg)");
}

}  // namespace

Experiment load_experiment_text(const std::string& text, const std::string& name,
                                const std::vector<std::string>& overrides) {
  common::YamlReader r(name);
  YAML::Node root = r.parse(text);
  for (const auto& o : overrides) {
    apply_override(root, o);
    r.set_from_command_line(o.substr(0, o.find('=')), o);
  }
  Experiment e;
  e.source = name;
  run_fields().read(r, root, e, "",
                    {"experiment", "tube", "base", "particles", "materials", "interactions", "hopper", "protocol", "numerics",
                     "sensors", "outputs", "shortcuts"});
  if (root["experiment"].IsDefined()) experiment_fields().read(r, root["experiment"], e);
  e.materials = sim::read_materials(r, r.require(root, "materials", ""), r.require(root, "interactions", ""));
  auto material = [&](const YAML::Node& n, const std::string& path) {
    const std::string m = r.string(n, path);
    if (e.materials.find(m) < 0) {
      std::string defined;
      for (int k = 0; k < e.materials.size(); ++k) defined += (k ? ", " : "") + e.materials.material(k).name;
      r.fail(n, path, "unknown material '" + m + "' (the materials section defines: " + defined + ")");
    }
  };
  read_tube(r, root, e, material);
  read_particles(r, root, e, material);
  add_tube_surface(e);
  read_hopper(r, root, e);
  read_protocol(r, root, e);
  if (root["numerics"].IsDefined()) numerics_fields().read(r, root["numerics"], e);
  if (root["outputs"].IsDefined()) output_fields().read(r, root["outputs"], e);
  if (root["shortcuts"].IsDefined()) shortcut_fields().read(r, root["shortcuts"], e.shortcuts);
  e.sensors = rig::read_acquisition(r, root["sensors"]);
  e.sensors.seed = e.seed;
  return e;
}

Experiment load_experiment_file(const std::string& path, const std::vector<std::string>& overrides) {
  return load_experiment_text(common::read_text_file(path), path, overrides);
}

std::string resolved_yaml(const Experiment& e) {
  std::ostringstream o;
  o.precision(10);
  const auto& mt = e.materials;
  o << "# Resolved experiment (every default filled in) from " << e.source << "\n";
  o << "experiment: " << experiment_fields().flow(e) << "\n";
  o << "tube: " << rig::tube_fields().flow(e.tube);
  {
    const int p = mt.find(e.particle_material), t = mt.find(e.tube.tube_contact_material());
    if (p >= 0 && t >= 0 && mt.has_pair(p, t)) o << "  # particle-tube friction " << mt.pair(p, t).friction;
  }
  o << "\nbase: " << rig::base_fields().flow(e.tube) << "\n";
  o << "particles: " << particle_fields().flow(e) << "  # " << e.particle_mass() << " kg each\n";
  // The roughened tube's surface is derived from tube.roughness / wall_friction, not stated.
  o << sim::materials_yaml(mt, e.tube.surface_material.empty() ? -1 : mt.find(e.tube.surface_material));
  const bool conical = e.hopper.kind == HopperSpec::Kind::Conical;
  o << "hopper: {"
    << hopper_fields().pairs(e.hopper, ", ", conical ? std::vector<std::string>{"release_radius", "exit_velocity"}
                                                      : std::vector<std::string>{"spread_angle"})
    << "}  # Beverloo flux " << beverloo_flux(e.hopper, e.particle_diameter) << " kg/s";
  if (conical) {
    const HopperStream stream(e.hopper, e.particle_diameter, e.flux(), 0.0);
    o << "; grains leave at " << stream.exit_speed() << " m/s through a " << 2 * stream.release_radius() << " m opening";
  }
  o << "\n";
  // The protocol as it will run: the step count, step mass and flux resolved.
  ProtocolSpec p = e.protocol;
  p.steps = e.step_count();
  p.step_mass = e.step_mass();
  p.flux = e.flux();
  p.loaded_mass.reset();
  o << "protocol:\n  " << protocol_fields().pairs(p, "\n  ") << "\n  # " << e.step_mass() / e.particle_mass()
    << " grains per step, a pour of " << e.pour_duration() << " s\n";
  o << run_fields().pairs(e, "\n") << "\n";
  o << "numerics: " << numerics_fields().flow(e) << "\n";
  o << "outputs: " << output_fields().flow(e) << "\n";
  o << "shortcuts:\n  " << shortcut_fields().pairs(e.shortcuts, "\n  ") << "\n";
  o << rig::acquisition_yaml(e.sensors);
  return o.str();
}

std::string experiment_keys_markdown() {
  std::string out;
  const Experiment e;
  const rig::AcquisitionSpec a = rig::default_acquisition();
  auto table = [&](const auto& section, const auto& defaults) {
    const std::string title = section.name().empty() ? "Top level" : "`" + section.name() + "`";
    out += common::markdown_table(title, section.doc(), common::key_rows(section, defaults, true));
  };
  table(run_fields(), e);
  table(experiment_fields(), e);
  table(rig::tube_fields(), e.tube);
  table(rig::base_fields(), e.tube);
  table(particle_fields(), e);
  table(sim::material_fields(), sim::Material{});
  table(sim::interaction_fields(), sim::PairInteraction{});
  table(hopper_fields(), e.hopper);
  table(protocol_fields(), e.protocol);
  table(numerics_fields(), e);
  table(output_fields(), e);
  table(shortcut_fields(), e.shortcuts);
  table(rig::sensors_fields(), a);
  table(rig::path_fields(), a.paths[0]);
  table(rig::noise_fields(), a.paths[0].noise);
  table(rig::step_window_fields(), rig::StepWindow{});
  table(rig::layer_fields(), a.layers);
  // A scene file's own sections (its materials, interactions and sensors are the tables above).
  const sim::Scene scene;
  auto scene_table = [&](const auto& section, const auto& defaults) {
    out += common::markdown_table("Scene files: `" + section.name() + "`", section.doc(), common::key_rows(section, defaults, true));
  };
  scene_table(sim::scene_fields(), scene);
  scene_table(sim::particle_spec_fields(), sim::ParticleSpec{});
  scene_table(sim::fill_fields(), sim::FillSpec{});
  scene_table(sim::plane_wall_fields(), sim::Wall{});
  scene_table(sim::cylinder_wall_fields(), sim::Wall{});
  scene_table(sim::scene_output_fields(), scene);
  return out;
}

// The reference case with every key written out: a file that runs as it stands.
std::string experiment_keys_yaml() {
  const Experiment e = load_experiment_text(reference_experiment_yaml(), reference_experiment_name());
  std::string out =
      "# The paper's reference case with every key of an experiment file, each with its unit, allowed range\n"
      "# and meaning (rig reference). A key commented out has no value here: a rule holds instead.\n";
  auto section = [&](const auto& table, const auto& values, const std::vector<std::string>& skip = {}) {
    out += "\n# " + table.doc() + "\n";
    if (!table.name().empty()) out += table.name() + ":\n";
    const std::string indent = table.name().empty() ? "" : "  ";
    std::vector<common::KeyRow> rows = common::key_rows(table, values, false);
    std::erase_if(rows, [&](const common::KeyRow& k) { return std::find(skip.begin(), skip.end(), k.key) != skip.end(); });
    out += common::annotated_yaml(rows, indent, indent);
  };
  section(run_fields(), e);
  section(experiment_fields(), e);
  section(rig::tube_fields(), e.tube);
  section(rig::base_fields(), e.tube);
  section(particle_fields(), e);
  const auto& mt = e.materials;
  const int surface = e.tube.surface_material.empty() ? -1 : mt.find(e.tube.surface_material);
  out += "\n# " + sim::material_fields().doc() + "\nmaterials:\n";
  for (int m = 0; m < mt.size(); ++m)
    if (m != surface)
      out += "  " + common::scalar_text(mt.material(m).name) + ":\n" +
             common::annotated_yaml(common::key_rows(sim::material_fields(), mt.material(m), false), "    ", "    ");
  out += "\n# " + sim::interaction_fields().doc() + "\ninteractions:\n";
  for (int a = 0; a < mt.size(); ++a)
    for (int b = a; b < mt.size(); ++b)
      if (mt.has_pair(a, b) && a != surface && b != surface) {
        sim::PairInteraction p;
        p.friction = mt.pair(a, b).friction;
        p.restitution = mt.pair(a, b).restitution;
        out += "  - between: [" + common::scalar_text(mt.material(a).name) + ", " + common::scalar_text(mt.material(b).name) + "]\n" +
               common::annotated_yaml(common::key_rows(sim::interaction_fields(), p, false), "    ", "    ");
      }
  section(hopper_fields(), e.hopper);
  section(protocol_fields(), e.protocol);
  section(numerics_fields(), e);
  section(output_fields(), e);
  section(shortcut_fields(), e.shortcuts);
  section(rig::sensors_fields(), e.sensors, {"seed", "realization"});  // an experiment's are its own
  out += "  paths:  # " + rig::path_fields().doc() + "\n";
  for (const rig::PathSensors& ps : e.sensors.paths) {
    out += common::annotated_yaml(common::key_rows(rig::path_fields(), ps, false), "      ", "    - ");
    out += "      noise:  # " + rig::noise_fields().doc() + "\n" +
           common::annotated_yaml(common::key_rows(rig::noise_fields(), ps.noise, false), "        ", "        ");
  }
  out += "  # steps:  # " + rig::step_window_fields().doc() + " For example:\n";
  out += "  #   - {" + rig::step_window_fields().pairs(rig::StepWindow{0.0, 45.0, 65.0}) + "}\n";
  out += "  # layers:  # " + rig::layer_fields().doc() + " For example:\n  #   " +
         rig::layer_fields().flow(rig::LayerSpec{"tube", e.particle_diameter, 30}) + "\n";
  return out;
}

}  // namespace protocols
