#include "sim/scene.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/random.hpp"
#include "common/yaml_reader.hpp"
#include "sim/scene_sections.hpp"

namespace sim {

using common::non_negative;
using common::positive;
using common::Range;
using common::read_text_file;

namespace {

int material_index(const YamlReader& r, const MaterialTable& t, const YAML::Node& n, const std::string& path) {
  const std::string name = r.string(n, path);
  const int m = t.find(name);
  if (m < 0) r.fail(n, path, "unknown material '" + name + "'");
  return m;
}

// `fill:` places `count` grains on a jittered lattice inside a vertical
// cylindrical region (for demos and benchmarks).
void read_fill(const YamlReader& r, const YAML::Node& fills, Scene& s) {
  r.expect_sequence(fills, "fill");
  for (std::size_t k = 0; k < fills.size(); ++k) {
    const std::string path = "fill[" + std::to_string(k) + "]";
    const YAML::Node f = fills[k];
    FillSpec fs;
    fill_fields().read(r, f, fs, path, {"material", "center"});
    const long long count = fs.count;
    const double radius = fs.radius, rr = fs.region_radius, z0 = fs.z_min, z1 = fs.z_max, speed = fs.speed;
    const int mat = material_index(r, s.materials, r.require(f, "material", path), path + ".material");
    const YAML::Node c = r.require(f, "center", path);
    if (!c.IsSequence() || c.size() != 2) r.fail(c, path + ".center", "expected [x, y] of the region's axis, m");
    const double cx = r.number(c[0], path + ".center[0]", Range{}), cy = r.number(c[1], path + ".center[1]", Range{});
    if ((rr / radius) * (rr / radius) > 1e8) r.fail(f, path, "region_radius / radius is too large for a lattice fill (over 1e4)");
    common::SplitMix64 rng{static_cast<std::uint64_t>(fs.seed)};
    const double a = 2.0 * radius * 1.05;  // lattice spacing leaves room for jitter
    const double jitter = 0.02 * radius;
    std::vector<Vec3> sites;
    for (double z = z0 + radius; z <= z1 - radius && static_cast<long long>(sites.size()) < count; z += a)
      for (double y = cy - rr + radius; y <= cy + rr - radius; y += a)
        for (double x = cx - rr + radius; x <= cx + rr - radius; x += a)
          if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= (rr - radius) * (rr - radius) &&
              static_cast<long long>(sites.size()) < count)
            sites.push_back({x, y, z});
    if (static_cast<long long>(sites.size()) < count) {
      std::ostringstream os;
      os << "the region holds only " << sites.size() << " grains on the fill lattice, " << count << " requested";
      r.fail(f, path + ".count", os.str());
    }
    for (const Vec3& site : sites) {
      ParticleSpec p;
      p.position = site + Vec3{(rng.uniform() - 0.5) * jitter, (rng.uniform() - 0.5) * jitter, (rng.uniform() - 0.5) * jitter};
      const Vec3 dir{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5};
      p.velocity = norm(dir) > 0 ? dir * (speed * rng.uniform() / norm(dir)) : Vec3{};
      p.radius = radius;
      p.material = mat;
      s.particles.push_back(p);
    }
  }
}

// The `particles:` list; returns each one's node (for messages about it).
std::vector<YAML::Node> read_particles(const YamlReader& r, const YAML::Node& ps, Scene& s) {
  std::vector<YAML::Node> nodes;
  r.expect_sequence(ps, "particles");
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const std::string path = "particles[" + std::to_string(k) + "]";
    const YAML::Node pn = ps[k];
    ParticleSpec p;
    particle_spec_fields().read(r, pn, p, path, {"material"});
    if (!(norm(p.position) < 1e3)) r.fail(pn["position"], path + ".position", "must lie within 1000 m of the origin");
    p.material = material_index(r, s.materials, r.require(pn, "material", path), path + ".material");
    s.particles.push_back(p);
    nodes.push_back(pn);
  }
  return nodes;
}

// Every pair that can meet needs an interaction.
void check_interactions(const YamlReader& r, const YAML::Node& root, const Scene& s) {
  std::vector<int> used;
  for (const auto& p : s.particles)
    if (std::find(used.begin(), used.end(), p.material) == used.end()) used.push_back(p.material);
  for (int a : used) {
    for (int b : used)
      if (!s.materials.has_pair(a, b))
        r.fail(root["interactions"], "interactions", "no interaction given between '" + s.materials.material(a).name +
                                                         "' and '" + s.materials.material(b).name + "'");
    for (const Wall& w : s.walls)
      if (!s.materials.has_pair(a, w.material))
        r.fail(root["interactions"], "interactions", "no interaction given between '" + s.materials.material(a).name +
                                                         "' and '" + s.materials.material(w.material).name +
                                                         "' (wall " + w.name + ")");
  }
}

// Initial geometry: no overlaps between grains, every grain inside the walls.
void check_initial_geometry(const YamlReader& r, const YAML::Node& root, const std::vector<YAML::Node>& particle_nodes,
                            const Scene& s) {
  auto where = [&](std::size_t i) -> YAML::Node {
    return i < particle_nodes.size() ? particle_nodes[i] : root["fill"];
  };
  auto pname = [&](std::size_t i) {
    return i < particle_nodes.size() ? "particles[" + std::to_string(i) + "]"
                                     : "fill (generated particle " + std::to_string(i) + ")";
  };
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    for (const Wall& w : s.walls) {
      Vec3 n;
      if (w.surface_gap(s.particles[i].position, s.particles[i].radius, n) < -s.allowed_initial_overlap * s.particles[i].radius)
        r.fail(where(i), pname(i), "particle overlaps wall '" + w.name + "' or lies outside it");
    }
  ParticleArrays pa;
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    pa.add(static_cast<std::int64_t>(i), s.particles[i].position, {}, {}, s.particles[i].radius, 1.0, 0);
  NeighborList nl;
  nl.build(pa, 0.0, 1);
  for (std::size_t i = 0; i < pa.size(); ++i)
    for (int k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const std::size_t j = nl.neighbor[k];
      const double d = norm(pa.position(i) - pa.position(j));
      if (d < pa.radius[i] + pa.radius[j] - s.allowed_initial_overlap * std::min(pa.radius[i], pa.radius[j]))
        r.fail(where(std::max(i, j)), pname(std::max(i, j)),
               "particle overlaps " + pname(std::min(i, j)) + " (centre distance " + std::to_string(d) +
                   " m < sum of radii)");
    }
}

// Checked here so that a bad time step is refused before anything runs.
void check_timestep(const YamlReader& r, const YAML::Node& sc, const Scene& s) {
  if (!s.timestep) return;
  const TimestepBound b = s.bound();
  if (*s.timestep <= b.stable) return;
  std::ostringstream os;
  os << *s.timestep << " s exceeds the stable bound " << b.stable << " s (set by the " << b.limiting
     << "; Rayleigh time " << b.rayleigh << " s, Hertz time " << b.hertz << " s); omit it to use "
     << b.recommended << " s";
  r.fail(sc["timestep"], "scene.timestep", os.str());
}

Scene parse_scene(const YamlReader& r, const YAML::Node& root, const std::vector<std::string>& other_sections) {
  Scene s;
  s.source = r.file();
  std::vector<std::string> keys = {"scene", "materials", "interactions", "walls", "particles", "fill", "output"};
  keys.insert(keys.end(), other_sections.begin(), other_sections.end());
  r.check_keys(root, "", keys);
  for (const std::string& name : other_sections)
    if (root[name].IsDefined()) s.other_sections[name].reset(root[name]);
  const YAML::Node sc = r.require(root, "scene", "");
  scene_fields().read(r, sc, s);
  s.materials = read_materials(r, r.require(root, "materials", ""), r.require(root, "interactions", ""));
  if (root["walls"].IsDefined()) s.walls = read_walls(r, root["walls"], s.materials);
  std::vector<YAML::Node> particle_nodes;
  if (root["particles"].IsDefined()) particle_nodes = read_particles(r, root["particles"], s);
  if (root["fill"].IsDefined()) read_fill(r, root["fill"], s);
  if (s.particles.empty()) r.fail(root, "particles", "the scene has no particles (give `particles:` or `fill:`)");
  if (root["output"].IsDefined()) scene_output_fields().read(r, root["output"], s);
  check_interactions(r, root, s);
  check_initial_geometry(r, root, particle_nodes, s);
  check_timestep(r, sc, s);
  return s;
}

}  // namespace

const common::Section<Scene>& scene_fields() {
  static const auto table = [] {
    common::Section<Scene> t("scene", "A scene's run length, numerics and gravity.");
    t.number("duration", &Scene::duration, positive("s"), "simulated time").required();
    t.optional_number("timestep", &Scene::timestep, positive("s"), "the recommended bound", "the DEM step (checked against the bound)");
    t.vector3("gravity", &Scene::gravity, "m/s^2", "the acceleration of gravity");
    t.choice("contact_law", &Scene::law, contact_law_names(), "LIGGGHTS 3.8's Hertz-Mindlin, or the corrected one");
    t.optional_number("skin", &Scene::skin, positive("m"), "10 % of the largest grain diameter", "the neighbour list's margin");
    t.optional_number("max_impact_speed", &Scene::max_impact_speed, positive("m/s"),
                      "twice the fastest grain's speed plus a free fall over the scene's height",
                      "the fastest impact the time step must resolve");
    t.number("allowed_initial_overlap", &Scene::allowed_initial_overlap, Range{0.0, 0.05, false, false, ""},
             "of the smaller radius (a saved state's static contacts)");
    t.integer("sort_every", &Scene::sort_every, 0, 1000000, "list builds between renumberings of the grains in cell order (0: never)");
    return t;
  }();
  return table;
}

const common::Section<Scene>& scene_output_fields() {
  static const auto table = [] {
    common::Section<Scene> t("output", "What a scene run writes besides its summary.");
    t.number("trajectory_interval", &Scene::trajectory_interval, non_negative("s"), "trajectory.csv's sample interval (0: none)");
    t.number("wall_force_interval", &Scene::wall_force_interval, non_negative("s"), "wall_forces.csv's (0: none)");
    t.flag("final_state", &Scene::write_final_state, "DIR/final_state.yaml, a scene to continue from");
    return t;
  }();
  return table;
}

const common::Section<FillSpec>& fill_fields() {
  static const auto table = [] {
    common::Section<FillSpec> t("fill[]", "Grains on a jittered lattice inside a vertical cylinder, besides its `material` (a name) "
                                          "and `center` ([x, y] of the cylinder's axis, m).");
    t.integer("count", &FillSpec::count, 1, 10000000, "grains").required();
    t.number("radius", &FillSpec::radius, positive("m"), "each grain's").required();
    t.number("region_radius", &FillSpec::region_radius, positive("m"), "the cylinder's").required();
    t.number("z_min", &FillSpec::z_min, Range{}, "the region's bottom, m").required();
    t.number("z_max", &FillSpec::z_max, Range{}, "its top, m").required();
    t.number("speed", &FillSpec::speed, non_negative("m/s"), "each grain's speed is up to this, in a random direction");
    t.integer("seed", &FillSpec::seed, 0, 1LL << 62, "the jitter's and the speeds' stream");
    return t;
  }();
  return table;
}

const common::Section<ParticleSpec>& particle_spec_fields() {
  static const auto table = [] {
    common::Section<ParticleSpec> t("particles[]", "One grain of a scene, besides its `material` (a name from `materials`).");
    t.vector3("position", &ParticleSpec::position, "m", "its centre").required();
    t.vector3("velocity", &ParticleSpec::velocity, "m/s", "at the start");
    t.vector3("angular_velocity", &ParticleSpec::angular_velocity, "rad/s", "at the start");
    t.number("radius", &ParticleSpec::radius, positive("m"), "the sphere's").required();
    return t;
  }();
  return table;
}

TimestepBound Scene::bound() const {
  std::vector<GrainKind> kinds;
  double vmax = 0.0, zmax = -1e300, zmin = 1e300;
  for (const auto& p : particles) {
    bool seen = false;
    for (auto& k : kinds)
      if (k.material == p.material) { seen = true; k.radius = std::min(k.radius, p.radius); }
    if (!seen) kinds.push_back({p.material, p.radius});
    vmax = std::max(vmax, norm(p.velocity) + norm(p.angular_velocity) * p.radius);
    zmax = std::max(zmax, p.position.z);
    zmin = std::min(zmin, p.position.z);
  }
  std::vector<int> wall_mats;
  for (const Wall& w : walls) {
    wall_mats.push_back(w.material);
    if (w.shape == WallShape::Plane) zmin = std::min(zmin, w.point.z);
  }
  // Largest relative impact speed: two grains head-on at the largest speed,
  // plus a free fall over the scene's height.
  const double fall = std::sqrt(2.0 * norm(gravity) * std::max(0.0, zmax - zmin));
  const double v = max_impact_speed ? *max_impact_speed : 2.0 * vmax + fall;
  return timestep_bound(materials, kinds, wall_mats, v);
}

double Scene::effective_timestep() const { return timestep ? *timestep : bound().recommended; }

Scene load_scene_text(const std::string& text, const std::string& name, const std::vector<std::string>& other_sections) {
  YamlReader r(name);
  return parse_scene(r, r.parse(text), other_sections);
}

Scene load_scene_file(const std::string& path, const std::vector<std::string>& other_sections) {
  return load_scene_text(read_text_file(path), path, other_sections);
}

DemSystem build_system(const Scene& scene, int threads, bool choose_workers) {
  SimulationSettings set;
  set.timestep = scene.effective_timestep();
  set.gravity = scene.gravity;
  set.law = scene.law;
  set.skin = scene.skin;
  if (scene.sort_every > 0) set.sort_every = scene.sort_every;  // the file's 0: never
  set.threads = threads;
  set.choose_workers = choose_workers;
  DemSystem sys(scene.materials, set);
  for (const Wall& w : scene.walls) sys.add_wall(w);
  for (const auto& p : scene.particles) sys.add_particle(p.position, p.velocity, p.angular_velocity, p.radius, p.material);
  return sys;
}

void write_scene_state(const Scene& scene, const DemSystem& sys, double duration, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path + " (" + std::strerror(errno) + ")");
  const MaterialTable& mt = scene.materials;
  std::fprintf(f, "# State at t = %.17g s of %s\nscene:\n  duration: %.17g\n", sys.time(), scene.source.c_str(), duration);
  if (scene.timestep) std::fprintf(f, "  timestep: %.17g\n", *scene.timestep);
  std::fprintf(f, "  gravity: [%.17g, %.17g, %.17g]\n  contact_law: %s\n", scene.gravity.x, scene.gravity.y,
               scene.gravity.z, contact_law_name(scene.law));
  if (scene.skin) std::fprintf(f, "  skin: %.17g\n", *scene.skin);
  if (scene.sort_every > 0) std::fprintf(f, "  sort_every: %d\n", scene.sort_every);
  std::fprintf(f, "  allowed_initial_overlap: 0.05  # static contacts of the saved state\n");
  if (scene.max_impact_speed) std::fprintf(f, "  max_impact_speed: %.17g\n", *scene.max_impact_speed);
  std::fprintf(f, "materials:\n");
  for (int m = 0; m < mt.size(); ++m)
    std::fprintf(f, "  %s: {youngs_modulus: %.17g, poisson_ratio: %.17g, density: %.17g}\n", mt.material(m).name.c_str(),
                 mt.material(m).youngs_modulus, mt.material(m).poisson_ratio, mt.material(m).density);
  std::fprintf(f, "interactions:\n");
  for (int a = 0; a < mt.size(); ++a)
    for (int b = a; b < mt.size(); ++b)
      if (mt.has_pair(a, b))
        std::fprintf(f, "  - {between: [%s, %s], friction: %.17g, restitution: %.17g}\n", mt.material(a).name.c_str(),
                     mt.material(b).name.c_str(), mt.pair(a, b).friction, mt.pair(a, b).restitution);
  if (!scene.walls.empty()) std::fprintf(f, "walls:\n");
  for (const Wall& w : scene.walls) {
    const char* dir = w.shape == WallShape::Plane ? "normal" : "axis";
    std::fprintf(f, "  - {name: %s, type: %s, point: [%.17g, %.17g, %.17g], %s: [%.17g, %.17g, %.17g], material: %s",
                 w.name.c_str(), w.shape == WallShape::Plane ? "plane" : "cylinder", w.point.x, w.point.y, w.point.z, dir,
                 w.direction.x, w.direction.y, w.direction.z, mt.material(w.material).name.c_str());
    if (w.shape == WallShape::Cylinder) {
      std::fprintf(f, ", radius: %.17g", w.radius);
      if (w.axial_min > -1e299 || w.axial_max < 1e299)
        std::fprintf(f, ", axial_extent: [%.17g, %.17g]", w.axial_min, w.axial_max);
    }
    std::fprintf(f, "}\n");
  }
  const ParticleArrays& p = sys.particles();
  std::fprintf(f, "particles:\n");
  for (std::size_t i = 0; i < p.size(); ++i)
    std::fprintf(f,
                 "  - {position: [%.17g, %.17g, %.17g], velocity: [%.17g, %.17g, %.17g], angular_velocity: [%.17g, "
                 "%.17g, %.17g], radius: %.17g, material: %s}\n",
                 p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i], p.radius[i],
                 mt.material(p.material[i]).name.c_str());
  std::fprintf(f, "output:\n  trajectory_interval: %.17g\n  wall_force_interval: %.17g\n", scene.trajectory_interval,
               scene.wall_force_interval);
  std::fclose(f);
}

namespace {

// The scene's time series (trajectory.csv, wall_forces.csv), each written
// every so many steps; closed when it goes out of scope, also on an error.
class SceneRecorder {
 public:
  SceneRecorder(const Scene& scene, const DemSystem& sys, const std::string& out_dir) : sys_(sys) {
    const double dt = sys.settings().timestep;
    auto every = [&](double interval) {
      return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : 0;
    };
    traj_every_ = every(scene.trajectory_interval);
    wf_every_ = every(scene.wall_force_interval);
    if (traj_every_ > 0) traj_ = open(out_dir + "/trajectory.csv", "time,id,x,y,z,vx,vy,vz,wx,wy,wz\n");
    if (wf_every_ > 0) wf_ = open(out_dir + "/wall_forces.csv", "time,wall,fx,fy,fz,tx,ty,tz,contacts\n");
  }
  ~SceneRecorder() { close(); }
  SceneRecorder(const SceneRecorder&) = delete;
  SceneRecorder& operator=(const SceneRecorder&) = delete;

  void close() {
    if (traj_) std::fclose(traj_);
    if (wf_) std::fclose(wf_);
    traj_ = wf_ = nullptr;
  }

  void write(std::int64_t s) {
    const double t = sys_.time();
    const ParticleArrays& p = sys_.particles();
    if (traj_ && s % traj_every_ == 0)
      for (std::size_t i = 0; i < p.size(); ++i)
        std::fprintf(traj_, "%.9e,%lld,%.12e,%.12e,%.12e,%.12e,%.12e,%.12e,%.12e,%.12e,%.12e\n", t,
                     static_cast<long long>(p.id[i]), p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i],
                     p.wy[i], p.wz[i]);
    if (wf_ && s % wf_every_ == 0)
      for (const Wall& w : sys_.walls())
        std::fprintf(wf_, "%.9e,%s,%.12e,%.12e,%.12e,%.12e,%.12e,%.12e,%d\n", t, w.name.c_str(), w.tally.force.x,
                     w.tally.force.y, w.tally.force.z, w.tally.torque.x, w.tally.torque.y, w.tally.torque.z,
                     w.tally.contacts);
  }

 private:
  static std::FILE* open(const std::string& path, const char* header) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + path + " (" + std::strerror(errno) + ")");
    std::fputs(header, f);
    return f;
  }
  const DemSystem& sys_;
  std::FILE* traj_ = nullptr;
  std::FILE* wf_ = nullptr;
  std::int64_t traj_every_ = 0, wf_every_ = 0;
};

void write_status(const std::string& out_dir, const std::string& text) {
  if (std::FILE* st = std::fopen((out_dir + "/run_status.txt").c_str(), "w")) {
    std::fputs(text.c_str(), st);
    std::fclose(st);
  }
}

// Keep what was written, say why the run stopped, and leave a restartable
// state when the state is still finite.
void record_stop(const Scene& scene, const DemSystem& sys, const std::string& out_dir, const SimulationError& e) {
  std::string note = "stopped at t = " + std::to_string(sys.time()) + " s: " + e.what() + "\n";
  bool finite = true;
  try { sys.check_finite(); } catch (const SimulationError&) { finite = false; }
  if (finite) {
    write_scene_state(scene, sys, scene.duration - sys.time(), out_dir + "/checkpoint.yaml");
    note += "the state at that moment is in checkpoint.yaml\n";
  }
  write_status(out_dir, note);
}

}  // namespace

RunSummary run_scene(const Scene& scene, const std::string& out_dir, const RunOptions& options) {
  DemSystem sys = build_system(scene, options.threads, options.choose_workers);
  const double dt = sys.settings().timestep;
  const auto steps = static_cast<std::int64_t>(std::llround(scene.duration / dt));
  std::filesystem::create_directories(out_dir);
  SceneRecorder rec(scene, sys, out_dir);
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;
  try {
    // The first step also evaluates the initial forces; rows start at t = dt.
    const std::int64_t last = std::max<std::int64_t>(steps, 1);  // a scene shorter than half a step still takes one
    for (std::int64_t s = 1; s <= last; ++s) {
      sys.step();
      if (options.after_step) options.after_step(sys);
      rec.write(s);
      if ((s & 1023) != 0) continue;
      sys.check_finite();
      const auto now = std::chrono::steady_clock::now();
      if (options.progress && now - last_report > std::chrono::seconds(5)) {
        last_report = now;
        const double el = std::chrono::duration<double>(now - start).count();
        std::fprintf(stderr, "  t = %.4f s of %.4f s (%.0f%%), %.1f s elapsed, about %.0f s left\n", sys.time(),
                     scene.duration, 100.0 * s / steps, el, el * (steps - s) / s);
      }
    }
    sys.check_finite();
  } catch (const SimulationError& e) {
    rec.close();
    record_stop(scene, sys, out_dir, e);
    throw;
  }
  rec.close();
  char status[96];
  std::snprintf(status, sizeof status, "complete: %lld steps, t = %.9g s\n", static_cast<long long>(sys.step_count()),
                sys.time());
  write_status(out_dir, status);
  if (scene.write_final_state) write_scene_state(scene, sys, scene.duration, out_dir + "/final_state.yaml");
  RunSummary sum;
  sum.steps = sys.step_count();
  sum.timestep = dt;
  sum.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const Wall& w : sys.walls()) sum.final_wall_forces.emplace_back(w.name, w.tally.force);
  const ParticleArrays& p = sys.particles();
  for (std::size_t i = 0; i < p.size(); ++i) sum.total_weight += p.mass[i] * norm(scene.gravity);
  return sum;
}

}  // namespace sim
