#include "protocols/experiment.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/units.hpp"
#include "common/yaml_reader.hpp"
#include "sensors/strain_gauge.hpp"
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
  r.check_keys(root, "", {"experiment", "tube", "base", "particles", "materials", "interactions", "hopper", "protocol",
                          "realizations", "seed", "numerics", "sensors", "outputs", "shortcuts"});
  if (root["experiment"].IsDefined()) {
    r.check_keys(root["experiment"], "experiment", {"name"});
    if (root["experiment"]["name"].IsDefined()) e.name = r.string(root["experiment"]["name"], "experiment.name");
  }
  e.materials = sim::read_materials(r, r.require(root, "materials", ""), r.require(root, "interactions", ""));
  auto material = [&](const YAML::Node& n, const std::string& path) {
    const std::string m = r.string(n, path);
    if (e.materials.find(m) < 0) {
      std::string defined;
      for (int k = 0; k < e.materials.size(); ++k) defined += (k ? ", " : "") + e.materials.material(k).name;
      r.fail(n, path, "unknown material '" + m + "' (the materials section defines: " + defined + ")");
    }
    return m;
  };

  const YAML::Node tube = r.require(root, "tube", "");
  r.check_keys(tube, "tube", {"diameter", "length", "gap", "roughness", "wall_friction", "material", "hanging"});
  if (tube["hanging"].IsDefined()) e.tube.hanging = r.boolean(tube["hanging"], "tube.hanging");
  e.tube.tube_diameter = r.number(r.require(tube, "diameter", "tube"), "tube.diameter", common::positive("m"));
  e.tube.tube_length = r.number(tube, "length", "tube", common::positive("m"), 0.30);
  e.tube.gap = r.number(tube, "gap", "tube", common::non_negative("m"), 0.0005);
  if (tube["roughness"].IsDefined()) {
    const std::string rough = r.string(tube["roughness"], "tube.roughness");
    try {
      e.tube.roughness = rig::parse_roughness(rough);
    } catch (const std::invalid_argument& ex) {
      r.fail(tube["roughness"], "tube.roughness", ex.what());
    }
  }
  if (tube["wall_friction"].IsDefined())
    e.tube.wall_friction = r.number(tube["wall_friction"], "tube.wall_friction", common::non_negative(""));
  if (tube["material"].IsDefined()) e.tube.tube_material = material(tube["material"], "tube.material");
  if (root["base"].IsDefined()) {
    r.check_keys(root["base"], "base", {"material"});
    if (root["base"]["material"].IsDefined()) e.tube.base_material = material(root["base"]["material"], "base.material");
  }

  const YAML::Node parts = r.require(root, "particles", "");
  r.check_keys(parts, "particles", {"diameter", "diameter_sd", "material"});
  {
    common::Range d;
    d.lo = 0.0; d.hi = e.tube.tube_diameter; d.unit = "m (below the tube diameter)";
    e.particle_diameter = r.number(r.require(parts, "diameter", "particles"), "particles.diameter", d);
  }
  if (parts["material"].IsDefined()) e.particle_material = material(parts["material"], "particles.material");
  {
    common::Range sd;
    sd.lo = 0.0; sd.lo_open = false; sd.hi = 0.25 * e.particle_diameter; sd.unit = "m (below a quarter of the diameter)";
    e.particle_diameter_sd = r.number(parts, "diameter_sd", "particles", sd, 0.0);
  }
  for (const std::string& wall_mat : {e.tube.tube_material, e.tube.base_material})
    if (!e.materials.has_pair(e.materials.find(e.particle_material), e.materials.find(wall_mat)))
      r.fail(root["interactions"], "interactions", "no interaction between '" + e.particle_material + "' and '" + wall_mat + "'");
  if (!e.materials.has_pair(e.materials.find(e.particle_material), e.materials.find(e.particle_material)))
    r.fail(root["interactions"], "interactions", "no interaction between '" + e.particle_material + "' grains");
  // The tube's roughness (or an explicit wall friction) sets the particle-wall
  // friction on the tube's surface only: a material of its own with the
  // tube's elastic properties and pairs, so a base of the same material keeps
  // its friction.
  if (e.tube.roughness != rig::Roughness::Smooth || e.tube.wall_friction) {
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

  if (root["hopper"].IsDefined()) {
    const YAML::Node h = root["hopper"];
    r.check_keys(h, "hopper", {"kind", "outlet_diameter", "beverloo_c", "beverloo_k", "bulk_density", "spread_angle",
                               "release_radius", "exit_velocity", "arrivals"});
    if (h["kind"].IsDefined()) {
      const std::string k = r.string(h["kind"], "hopper.kind");
      if (k != "point" && k != "conical") r.fail(h["kind"], "hopper.kind", "allowed: point, conical");
      e.hopper.kind = k == "conical" ? HopperSpec::Kind::Conical : HopperSpec::Kind::Point;
    }
    {
      common::Range spread;
      spread.lo = 0.0; spread.hi = 45.0; spread.lo_open = false; spread.hi_open = false; spread.unit = "deg from the vertical";
      e.hopper.spread_angle = r.number(h, "spread_angle", "hopper", spread, e.hopper.spread_angle);
    }
    if (h["arrivals"].IsDefined()) {
      const std::string a = r.string(h["arrivals"], "hopper.arrivals");
      if (a != "poisson" && a != "regular") r.fail(h["arrivals"], "hopper.arrivals", "allowed: poisson, regular");
      e.hopper.poisson_arrivals = a == "poisson";
    }
    common::Range out;
    out.lo = 0.0; out.hi = e.tube.tube_diameter; out.unit = "m (inside the tube)";
    e.hopper.outlet_diameter = r.number(h, "outlet_diameter", "hopper", out, e.hopper.outlet_diameter);
    e.hopper.beverloo_c = r.number(h, "beverloo_c", "hopper", common::positive(""), e.hopper.beverloo_c);
    e.hopper.beverloo_k = r.number(h, "beverloo_k", "hopper", common::non_negative(""), e.hopper.beverloo_k);
    e.hopper.bulk_density = r.number(h, "bulk_density", "hopper", common::positive("kg/m^3"), e.hopper.bulk_density);
    e.hopper.release_radius = r.number(h, "release_radius", "hopper", common::non_negative("m"), e.hopper.release_radius);
    e.hopper.exit_velocity = r.number(h, "exit_velocity", "hopper", common::non_negative("m/s"), e.hopper.exit_velocity);
    // Each kind's own keys (the other kind's may stay at their defaults): a
    // conical hopper's exit velocity and release region follow from its
    // outlet and flux; a point source has no cone.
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
  const double release_radius =
      e.hopper.kind == HopperSpec::Kind::Conical
          ? 0.5 * std::max(0.0, e.hopper.outlet_diameter - e.hopper.beverloo_k * e.particle_diameter)
          : (e.hopper.release_radius > 0 ? e.hopper.release_radius : 0.5 * e.hopper.outlet_diameter);
  if (release_radius > 0.5 * e.tube.tube_diameter - 0.5 * e.particle_diameter)
    r.fail(root["hopper"], e.hopper.kind == HopperSpec::Kind::Conical ? "hopper.outlet_diameter" : "hopper.release_radius",
           "the release region must fit inside the tube");

  const YAML::Node p = r.require(root, "protocol", "");
  r.check_keys(p, "protocol", {"steps", "step_mass", "loaded_mass", "waiting_time", "averaging_window", "flux",
                               "release_height", "pour_height_above_surface", "radial_velocity"});
  if (p["steps"].IsDefined()) e.protocol.steps = static_cast<int>(r.integer(p["steps"], "protocol.steps", 1, 1000));
  if (p["step_mass"].IsDefined()) e.protocol.step_mass = r.number(p["step_mass"], "protocol.step_mass", common::positive("kg"));
  if (p["loaded_mass"].IsDefined())
    e.protocol.loaded_mass = r.number(p["loaded_mass"], "protocol.loaded_mass", common::positive("kg"));
  e.protocol.waiting_time = r.number(p, "waiting_time", "protocol", common::positive("s"), e.protocol.waiting_time);
  {
    common::Range w;
    w.lo = 0.0; w.hi = e.protocol.waiting_time; w.hi_open = false; w.unit = "s (within the waiting time)";
    e.protocol.averaging_window = r.number(p, "averaging_window", "protocol", w, e.protocol.averaging_window);
  }
  if (p["flux"].IsDefined()) e.protocol.flux = r.number(p["flux"], "protocol.flux", common::positive("kg/s"));
  else if (!(e.flux() > 0))
    r.fail(root["hopper"], "hopper.outlet_diameter", "the outlet is too small for the grains: Beverloo gives no flow");
  {
    common::Range h;
    h.lo = 0.0; h.hi = e.tube.gap + e.tube.tube_length; h.hi_open = false; h.unit = "m (within the tube)";
    e.protocol.release_height = r.number(p, "release_height", "protocol", h, e.protocol.release_height);
  }
  if (p["pour_height_above_surface"].IsDefined())
    e.protocol.pour_height_above_surface =
        r.number(p["pour_height_above_surface"], "protocol.pour_height_above_surface", common::positive("m"));
  e.protocol.radial_velocity = r.number(p, "radial_velocity", "protocol", common::non_negative("m/s"), 0.0);
  // A step mass (and the whole fill) must fit into the tube at a loose packing of 0.55.
  {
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

  if (root["realizations"].IsDefined()) e.realizations = static_cast<int>(r.integer(root["realizations"], "realizations", 1, 1000));
  if (root["seed"].IsDefined()) e.seed = static_cast<std::uint64_t>(r.integer(root["seed"], "seed", 0, 1LL << 62));
  if (root["numerics"].IsDefined()) {
    const YAML::Node n = root["numerics"];
    r.check_keys(n, "numerics", {"timestep", "contact_law", "max_overlap", "energy_tolerance"});
    if (n["timestep"].IsDefined()) e.timestep = r.number(n["timestep"], "numerics.timestep", common::positive("s"));
    e.max_overlap = r.number(n, "max_overlap", "numerics", common::Range{0.0, 0.5, true, false, "of the radius"}, e.max_overlap);
    e.energy_tolerance = r.number(n, "energy_tolerance", "numerics", common::Range{0.0, 10.0, true, false, ""}, e.energy_tolerance);
    if (n["contact_law"].IsDefined()) {
      const std::string law = r.string(n["contact_law"], "numerics.contact_law");
      if (law == "liggghts") e.law = sim::ContactLaw::Liggghts;
      else if (law == "corrected") e.law = sim::ContactLaw::Corrected;
      else r.fail(n["contact_law"], "numerics.contact_law", "unknown law '" + law + "' (allowed: liggghts, corrected)");
    }
  }
  if (root["outputs"].IsDefined()) {
    r.check_keys(root["outputs"], "outputs", {"snapshot_interval"});
    e.snapshot_interval = r.number(root["outputs"], "snapshot_interval", "outputs", common::non_negative("s"), 0.0);
  }
  if (root["shortcuts"].IsDefined()) {
    const YAML::Node n = root["shortcuts"];
    const std::string q = "shortcuts";
    r.check_keys(n, q, {"quiet_fast_forward", "quiet_speed", "quiet_force_change", "quiet_confirmation", "check_fast_forward",
                        "sleeping", "sleep_speed", "sleep_acceleration", "sleep_time", "wake_force", "deep_bed_depth", "ballistic",
                        "adaptive_timestep", "max_timestep", "oscillation_fraction", "hertz_fraction"});
    ShortcutSpec& s = e.shortcuts;
    auto flag = [&](const char* key, bool& v) { if (n[key].IsDefined()) v = r.boolean(n[key], q + "." + key); };
    auto fraction = [](const char* unit) {
      common::Range f;
      f.lo = 0.0; f.lo_open = true; f.hi = 1.0; f.hi_open = false; f.unit = unit;
      return f;
    };
    flag("quiet_fast_forward", s.quiet_fast_forward);
    flag("check_fast_forward", s.check_fast_forward);
    flag("sleeping", s.dem.sleeping);
    flag("ballistic", s.dem.ballistic);
    flag("adaptive_timestep", s.dem.adaptive_timestep);
    s.quiet_speed = r.number(n, "quiet_speed", q, common::positive("m/s"), s.quiet_speed);
    s.quiet_force_change = r.number(n, "quiet_force_change", q, fraction("(fraction of the loaded weight)"), s.quiet_force_change);
    s.quiet_confirmation = r.number(n, "quiet_confirmation", q, common::positive("s"), s.quiet_confirmation);
    s.dem.sleep_speed = r.number(n, "sleep_speed", q, common::positive("m/s"), s.dem.sleep_speed);
    s.dem.sleep_acceleration = r.number(n, "sleep_acceleration", q, common::positive("(multiple of g)"), s.dem.sleep_acceleration);
    s.dem.sleep_time = r.number(n, "sleep_time", q, common::positive("s"), s.dem.sleep_time);
    s.dem.wake_force = r.number(n, "wake_force", q, fraction("(fraction of the grain's weight)"), s.dem.wake_force);
    s.deep_bed_depth = r.number(n, "deep_bed_depth", q, common::non_negative("m (0: off)"), s.deep_bed_depth);
    s.dem.max_timestep = r.number(n, "max_timestep", q, common::non_negative("s (0: the stable bound)"), s.dem.max_timestep);
    s.dem.oscillation_fraction = r.number(n, "oscillation_fraction", q, fraction(""), s.dem.oscillation_fraction);
    s.dem.hertz_fraction = r.number(n, "hertz_fraction", q, fraction(""), s.dem.hertz_fraction);
  }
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
  o << "experiment: {name: " << e.name << "}\n";
  o << "tube: {diameter: " << e.tube.tube_diameter << ", length: " << e.tube.tube_length << ", gap: " << e.tube.gap
    << ", roughness: " << (e.tube.roughness == rig::Roughness::Smooth ? "smooth" : e.tube.roughness == rig::Roughness::P120 ? "P120" : "P40")
;
  if (e.tube.wall_friction) o << ", wall_friction: " << *e.tube.wall_friction;
  o << ", material: " << e.tube.tube_material;
  if (e.tube.hanging) o << ", hanging: true";
  o << "}";
  {
    const int p = mt.find(e.particle_material), t = mt.find(e.tube.tube_contact_material());
    if (p >= 0 && t >= 0 && mt.has_pair(p, t)) o << "  # particle-tube friction " << mt.pair(p, t).friction;
  }
  o << "\n";
  o << "base: {material: " << e.tube.base_material << "}\n";
  o << "particles: {diameter: " << e.particle_diameter << ", diameter_sd: " << e.particle_diameter_sd << ", material: " << e.particle_material << "}  # "
    << e.particle_mass() << " kg each\n";
  o << "materials:\n";
  // The roughened tube's surface is derived from tube.roughness / wall_friction, not stated.
  const int surface = e.tube.surface_material.empty() ? -1 : mt.find(e.tube.surface_material);
  for (int m = 0; m < mt.size(); ++m) {
    if (m == surface) continue;
    o << "  " << mt.material(m).name << ": {youngs_modulus: " << mt.material(m).youngs_modulus
      << ", poisson_ratio: " << mt.material(m).poisson_ratio << ", density: " << mt.material(m).density << "}\n";
  }
  o << "interactions:\n";
  for (int a = 0; a < mt.size(); ++a)
    for (int b = a; b < mt.size(); ++b)
      if (mt.has_pair(a, b) && a != surface && b != surface)
        o << "  - {between: [" << mt.material(a).name << ", " << mt.material(b).name << "], friction: " << mt.pair(a, b).friction
          << ", restitution: " << mt.pair(a, b).restitution << "}\n";
  const bool conical = e.hopper.kind == HopperSpec::Kind::Conical;
  o << "hopper: {kind: " << (conical ? "conical" : "point") << ", outlet_diameter: " << e.hopper.outlet_diameter
    << ", beverloo_c: " << e.hopper.beverloo_c << ", beverloo_k: " << e.hopper.beverloo_k << ", bulk_density: " << e.hopper.bulk_density;
  if (conical) o << ", spread_angle: " << e.hopper.spread_angle;
  else o << ", release_radius: " << e.hopper.release_radius << ", exit_velocity: " << e.hopper.exit_velocity;
  o << ", arrivals: " << (e.hopper.poisson_arrivals ? "poisson" : "regular") << "}  # Beverloo flux "
    << beverloo_flux(e.hopper, e.particle_diameter) << " kg/s";
  if (conical) {
    const HopperStream stream(e.hopper, e.particle_diameter, e.flux(), 0.0);
    o << "; grains leave at " << stream.exit_speed() << " m/s through a " << 2 * stream.release_radius() << " m opening";
  }
  o << "\n";
  o << "protocol:\n  steps: " << e.step_count() << "\n  step_mass: " << e.step_mass() << "  # " << e.step_mass() / e.particle_mass()
    << " grains\n  waiting_time: " << e.protocol.waiting_time << "\n  averaging_window: " << e.protocol.averaging_window
    << "\n  flux: " << e.flux() << "  # pour of " << e.pour_duration() << " s\n  release_height: " << e.protocol.release_height << "\n";
  if (e.protocol.pour_height_above_surface) o << "  pour_height_above_surface: " << *e.protocol.pour_height_above_surface << "\n";
  o << "  radial_velocity: " << e.protocol.radial_velocity << "\n";
  o << "realizations: " << e.realizations << "\nseed: " << e.seed << "\n";
  o << "numerics: {contact_law: " << (e.law == sim::ContactLaw::Liggghts ? "liggghts" : "corrected");
  if (e.timestep) o << ", timestep: " << *e.timestep;
  o << ", max_overlap: " << e.max_overlap << ", energy_tolerance: " << e.energy_tolerance << "}\n";
  if (e.snapshot_interval > 0) o << "outputs: {snapshot_interval: " << e.snapshot_interval << "}\n";
  {
    const ShortcutSpec& s = e.shortcuts;
    auto b = [](bool v) { return v ? "true" : "false"; };
    o << "shortcuts:\n  quiet_fast_forward: " << b(s.quiet_fast_forward) << "\n  quiet_speed: " << s.quiet_speed
      << "\n  quiet_force_change: " << s.quiet_force_change << "\n  quiet_confirmation: " << s.quiet_confirmation
      << "\n  check_fast_forward: " << b(s.check_fast_forward) << "\n  sleeping: " << b(s.dem.sleeping)
      << "\n  sleep_speed: " << s.dem.sleep_speed << "\n  sleep_acceleration: " << s.dem.sleep_acceleration
      << "\n  sleep_time: " << s.dem.sleep_time << "\n  wake_force: " << s.dem.wake_force << "\n  deep_bed_depth: " << s.deep_bed_depth << "\n  ballistic: " << b(s.dem.ballistic)
      << "\n  adaptive_timestep: " << b(s.dem.adaptive_timestep) << "\n  max_timestep: " << s.dem.max_timestep
      << "\n  oscillation_fraction: " << s.dem.oscillation_fraction << "\n  hertz_fraction: " << s.dem.hertz_fraction << "\n";
  }
  o << "sensors:\n  sample_rate: " << e.sensors.sample_rate << "\n  pre_record: " << e.sensors.pre_record << "\n  tare: "
    << e.sensors.tare << "\n  paths:\n";
  for (const auto& ps : e.sensors.paths)
    o << "    - {name: " << ps.path.name << ", wall: " << ps.path.wall << ", direction: " << (ps.path.sign > 0 ? "up" : "down")
      << ", resolution: " << ps.resolution_kg << ", natural_frequency: " << ps.path.mount.natural_frequency
      << ", damping_ratio: " << ps.path.mount.damping_ratio << ", effective_mass: " << ps.path.mount.effective_mass
      << ",\n       noise: {white_share: " << ps.noise.white_share << ", pink_share: " << ps.noise.pink_share
      << ", hum_share: " << ps.noise.hum_share << ", mains_hz: " << ps.noise.mains_hz << ", harmonics: " << ps.noise.harmonics
      << ", drift_per_second: " << ps.noise.drift_per_second / common::kGravity << "}}\n";
  return o.str();
}

}  // namespace protocols
