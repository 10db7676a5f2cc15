#include "demo.hpp"
#include <memory>
#include "command_inputs.hpp"
#include "commands.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>
#include <numeric>

#include <unistd.h>

#include "common/units.hpp"
#include "common/yaml_reader.hpp"
#include "protocols/run_cost.hpp"
#include "protocols/step_filling.hpp"
#include "sensors/strain_gauge.hpp"

namespace fs = std::filesystem;

// The viewer, built by web/build into the binary (app/demo_assets.S).
extern "C" const char rig_demo_bundle[], rig_demo_bundle_end[], rig_demo_template[], rig_demo_template_end[];

namespace rig_app {

namespace {

std::string base64(const std::vector<std::uint8_t>& b) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((b.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < b.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{b[i]} << 16) | (i + 1 < b.size() ? std::uint32_t{b[i + 1]} << 8 : 0u) |
                            (i + 2 < b.size() ? std::uint32_t{b[i + 2]} : 0u);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < b.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < b.size() ? k[v & 63] : '=';
  }
  return out;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// The binary block: arrays appended at 8-byte boundaries, each named in the JSON.
struct Block {
  std::vector<std::uint8_t> bytes;
  std::string index;
  template <class T>
  void add(const char* name, const std::vector<T>& v, const char* type) {
    while (bytes.size() % 8) bytes.push_back(0);
    if (!index.empty()) index += ",";
    index += std::string("\"") + name + "\":[" + std::to_string(bytes.size()) + "," + std::to_string(v.size()) + ",\"" +
             type + "\"]";
    const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
    bytes.insert(bytes.end(), p, p + v.size() * sizeof(T));
  }
};


}  // namespace

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::vector<std::string> demo_presets() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& f : fs::directory_iterator(shipped_path("examples/demo"), ec))
    if (f.path().extension() == ".yaml") out.push_back(f.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

protocols::Experiment load_demo(const std::string& preset_or_file, const std::vector<std::string>& overrides,
                                std::string* name) {
  std::string file = preset_or_file;
  if (!fs::exists(file)) {
    const auto presets = demo_presets();
    if (std::find(presets.begin(), presets.end(), preset_or_file) == presets.end()) {
      std::string list;
      for (const auto& p : presets) {
        if (!list.empty()) list += ", ";
        list += p;
      }
      throw common::InputError("rig demo: '" + preset_or_file + "' is neither a file nor a preset; presets: " + list);
    }
    file = shipped_path("examples/demo") + "/" + preset_or_file + ".yaml";
  }
  if (name) *name = fs::path(file).stem().string();
  auto e = protocols::load_experiment_file(file, overrides);
  check_demo_size(e, file);
  return e;
}

void check_demo_size(const protocols::Experiment& e, const std::string& source) {
  const auto cost = protocols::estimate_run_cost(e);
  const double seconds = cost.seconds * e.realizations;
  if (seconds > kDemoMaxSeconds || cost.grains > kDemoMaxGrains) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "%s: too large for a demo: %.0f grains, expected about %.0f s on one core (a demo takes at most %.0f "
                  "grains and %.0f s). Make it smaller (fewer steps, a smaller step_mass) or run it with: rig run %s",
                  source.c_str(), cost.grains, seconds, kDemoMaxGrains, kDemoMaxSeconds, source.c_str());
    throw common::InputError(buf);
  }
}

namespace {

// The grains at each frame, in id order: positions, radii, speeds and the
// load each carries in its own weights (it grows with depth, and the wall
// contacts show: the net force of a grain at rest is its weight alone).
struct Frames {
  std::vector<double> time;
  std::vector<std::uint32_t> start{0};
  std::vector<float> position, radius, speed, load;
  void record(const sim::DemSystem& sys) {
    const auto& p = sys.particles();
    std::vector<std::size_t> order(p.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
    const std::vector<double> carried = sys.contact_load();
    for (std::size_t i : order) {
      position.insert(position.end(), {static_cast<float>(p.x[i]), static_cast<float>(p.y[i]), static_cast<float>(p.z[i])});
      radius.push_back(static_cast<float>(p.radius[i]));
      speed.push_back(static_cast<float>(norm(p.velocity(i))));
      load.push_back(static_cast<float>(carried[i] / (common::kGravity * p.mass[i])));
    }
    time.push_back(sys.time());
    start.push_back(static_cast<std::uint32_t>(radius.size()));
  }
};

// The acquisition's traces, block by block: wall gauge, wall truth, base gauge, base truth (kg).
std::array<std::vector<float>, 4> traces_of(const rig::AcquisitionResult& acquisition) {
  std::array<std::vector<float>, 4> trace;
  rig::RecordReader reader(acquisition);
  std::vector<rig::PathRecord> block;
  while (reader.next(block))
    for (const auto& path : block) {
      const int q = path.name == "wall" ? 0 : path.name == "base" ? 2 : -1;
      if (q < 0) continue;
      for (double v : path.value_kg) trace[q].push_back(static_cast<float>(v));
      for (double v : path.truth_n) trace[q + 1].push_back(static_cast<float>(v / common::kGravity));
    }
  return trace;
}

// Each step's window and values as the page reads them; a short pour is also warned of.
std::string steps_json(const protocols::Experiment& e, const protocols::RealizationResult& r, const std::string& name) {
  std::string steps;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const auto& s = r.steps[k];
    const auto& w = r.acquisition.steps.at(k).window;
    const double m = s.loaded_mass_kg;
    steps += std::string(k ? "," : "") + "{\"index\":" + std::to_string(s.step) + ",\"start\":" + num(w.start) +
             ",\"average_from\":" + num(w.average_from) + ",\"end\":" + num(w.end) + ",\"loaded_mass\":" + num(m) +
             ",\"h_over_d\":" + num(s.h_over_d) + ",\"release_height\":" + num(s.release_height_m) + ",\"wall_norm\":" + num(s.wall_force_kg / m) +
             ",\"base_norm\":" + num(s.base_force_kg / m) + ",\"dem_wall_norm\":" + num(s.dem_wall_force_kg / m) +
             ",\"dem_base_norm\":" + num(s.dem_base_force_kg / m) + ",\"wall_gauge\":" + num(s.wall_force_kg) +
             ",\"dem_wall\":" + num(s.dem_wall_force_kg) + ",\"poured_share\":" +
             num(static_cast<double>(s.grains) / e.grains_per_step()) + ",\"short_pour\":" + json_string(e.short_pour_note(s.grains)) +
             "}";
    if (const std::string note = e.short_pour_note(s.grains); !note.empty())
      std::fprintf(stderr, "rig demo: warning: %s, step %d: %s\n", name.c_str(), s.step, note.c_str());
  }
  return steps;
}

// The scene the page draws: the tube, the grains' size and the protocol.
std::string scene_json(const protocols::Experiment& e, const rig::AcquisitionResult& acquisition) {
  const int pm = e.materials.find(e.particle_material);
  return ",\"tube\":{\"diameter\":" + num(e.tube.tube_diameter) + ",\"length\":" + num(e.tube.tube_length) +
         ",\"gap\":" + num(e.tube.gap) + ",\"wall_friction\":" + num(e.tube.wall_friction_value()) + "}" +
         ",\"particle_diameter\":" + num(e.particle_diameter) +
         ",\"youngs_modulus\":" + num(pm >= 0 ? e.materials.material(pm).youngs_modulus : NAN) +
         ",\"release_height\":" + num(e.protocol.release_height) + ",\"pour_height_above_surface\":" +
         (e.protocol.pour_height_above_surface ? num(*e.protocol.pour_height_above_surface) : "null") +
         ",\"release_radius\":" + num(e.hopper.release_radius > 0 ? e.hopper.release_radius : 0.5 * e.hopper.outlet_diameter) +
         ",\"radial_velocity\":" + num(e.protocol.radial_velocity) + ",\"flux\":" + num(e.flux()) +
         ",\"step_mass\":" + num(e.step_mass()) + ",\"sample_rate\":" + num(acquisition.sample_rate) +
         ",\"pre_record\":" + num(acquisition.pre_record);
}

}  // namespace

DemoRun record_demo(const protocols::Experiment& e, const std::string& name, const std::function<void(double)>& progress,
                    const std::atomic<bool>* cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  Frames frames;
  protocols::RealizationControl control;
  control.frame_interval = 1.0 / 30.0;
  control.on_frame = [&](const sim::DemSystem& sys) {
    if (cancel && cancel->load()) throw DemoCancelled{};
    frames.record(sys);
  };
  const double total_time = e.step_count() * (e.pour_duration() + e.protocol.waiting_time);
  control.progress = [&](const protocols::ProgressInfo& pi) {
    if (cancel && cancel->load()) throw DemoCancelled{};
    if (progress) progress(std::min(1.0, pi.sim_time / total_time));
  };
  auto one = e;
  one.realizations = 1;
  // Realization 0 (the first, as rig run numbers them from 0): the same pour as rig run -j1.
  const protocols::RealizationResult r = protocols::run_realization(one, 0, 1, control);
  const auto trace = traces_of(r.acquisition);
  Block b;
  b.add("frame_time", frames.time, "f64");
  b.add("frame_start", frames.start, "u32");
  b.add("position", frames.position, "f32");
  b.add("radius", frames.radius, "f32");
  b.add("speed", frames.speed, "f32");
  b.add("load", frames.load, "f32");
  b.add("wall_gauge", trace[0], "f32");
  b.add("wall_truth", trace[1], "f32");
  b.add("base_gauge", trace[2], "f32");
  b.add("base_truth", trace[3], "f32");
  const std::string steps = steps_json(e, r, name);
  DemoRun run;
  run.name = name;
  run.run_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.json = "{\"name\":" + json_string(name) + ",\"title\":" + json_string(e.name) + scene_json(e, r.acquisition) +
             ",\"run_seconds\":" + num(run.run_seconds) + ",\"steps\":[" + steps + "],\"arrays\":{" + b.index + "},\"data\":\"" +
             base64(b.bytes) + "\"}";
  return run;
}

bool demo_page_built() { return rig_demo_bundle_end - rig_demo_bundle > 16; }

std::string demo_page(const std::vector<DemoRun>& runs, bool live, const std::string& live_preset) {
  if (!demo_page_built())
    throw common::InputError("rig demo: this build has no browser page (esbuild or web/node_modules were missing when it "
                          "was built): run scripts/setup, then build again");
  std::string page(rig_demo_template, rig_demo_template_end);
  std::string bundle(rig_demo_bundle, rig_demo_bundle_end);
  // A script may not contain "</script": the bundle and the data never need it
  // but are escaped anyway.
  auto escape_script = [](std::string s) {
    for (std::size_t i = 0; (i = s.find("</script", i)) != std::string::npos;) s.replace(i, 2, "<\\/");
    return s;
  };
  std::string data = "[";
  for (std::size_t k = 0; k < runs.size(); ++k) data += (k ? "," : "") + runs[k].json;
  data += "]";
  const std::string config = std::string("{\"live\":") + (live ? "true" : "false") + ",\"preset\":" + live_preset + "}";
  auto put = [&](const std::string& mark, const std::string& text) {
    const auto at = page.find(mark);
    if (at == std::string::npos) throw common::InputError("rig demo: the page template lacks " + mark);
    page.replace(at, mark.size(), text);
  };
  put("/*RIG_CONFIG*/", escape_script(config));
  put("/*RIG_RUNS*/", escape_script(data));
  put("/*RIG_BUNDLE*/", escape_script(bundle));
  return page;
}

int demo_command(std::vector<std::string> names, const std::string& out_dir, const std::vector<std::string>& overrides,
                 bool quiet) {
  if (names.empty()) names = {"high_pour", "low_pour"};
  if (names.size() > 2) throw common::InputError("rig demo: at most two presets or files side by side (given " + std::to_string(names.size()) + ")");
  if (!demo_page_built()) demo_page({}, false);  // says what is missing
  std::vector<protocols::Experiment> scenes;
  std::vector<std::string> labels(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) scenes.push_back(load_demo(names[k], overrides, &labels[k]));
  std::vector<DemoRun> runs(names.size());
  std::vector<std::string> errors(names.size());
  std::vector<std::atomic<double>> done(names.size());
  std::vector<std::thread> threads;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < names.size(); ++k)
    threads.emplace_back([&, k] {
      try {
        runs[k] = record_demo(scenes[k], labels[k], [&, k](double f) { done[k] = f; });
      } catch (const std::exception& ex) {
        errors[k] = ex.what();
      }
      done[k] = 1.0;
    });
  if (!quiet) {
    for (;;) {
      double least = 1.0;
      for (const auto& d : done) least = std::min(least, d.load());
      std::string line;
      for (std::size_t k = 0; k < names.size(); ++k) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%s%s %3.0f %%", k ? ", " : "", labels[k].c_str(), 100.0 * done[k].load());
        line += buf;
      }
      // One line redrawn on a terminal, a line every 5 s into a file.
      const bool tty = isatty(2);
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (tty || least >= 1.0 || std::fmod(elapsed, 5.0) < 0.5)
        std::fprintf(stderr, tty ? "\rrig demo: %s, %.0f s " : "rig demo: %s, %.0f s\n", line.c_str(), elapsed);
      if (least >= 1.0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    if (isatty(2)) std::fprintf(stderr, "\n");
  }
  for (auto& t : threads) t.join();
  for (std::size_t k = 0; k < names.size(); ++k)
    if (!errors[k].empty()) throw common::InputError("rig demo: " + labels[k] + ": " + errors[k]);
  fs::create_directories(out_dir);
  const fs::path page = fs::path(out_dir) / "demo.html";
  {
    std::ofstream f(page.string() + ".part", std::ios::binary);
    f << demo_page(runs, false);
    if (!f) throw common::InputError(page.string() + ": cannot write the page");
  }
  fs::rename(page.string() + ".part", page);
  if (!quiet)
    for (const auto& r : runs) std::printf("%s: run in %.1f s\n", r.name.c_str(), r.run_seconds);
  std::printf("wrote %s (%.1f MB): open it in a browser\n", page.c_str(), static_cast<double>(fs::file_size(page)) / 1e6);
  return 0;
}

namespace {
struct DemoOptions {
  std::vector<std::string> names, overrides;
  std::string out = "out/demo";
  bool serve = false, quiet = false;
  int port = 8765;
};
}  // namespace

Command add_demo_command(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  auto* cmd = app.add_subcommand("demo", "a small pour for teaching, in a browser page: the grains in 3D beside the gauge traces");
  cmd->add_option("presets", o->names, "one or two presets (examples/demo/NAME.yaml) or experiment files, side by side "
                                       "(default: high_pour low_pour)");
  cmd->add_option("--out,-o", o->out, "where demo.html goes (with --serve: the directory served)")->capture_default_str();
  add_set_option(cmd, o->overrides);
  cmd->add_flag("--serve", o->serve, "live mode: a page on http://127.0.0.1:PORT/ whose sliders rerun the scene");
  cmd->add_option("--port", o->port, "port of --serve (on 127.0.0.1 only)")->check(CLI::Range(1024, 65535))->capture_default_str();
  cmd->add_flag("--quiet,-q", o->quiet, "no progress lines");
  return {cmd, [o] {
            if (!o->serve) return demo_command(o->names, o->out, o->overrides, o->quiet);
            if (o->names.size() > 1 || !o->overrides.empty())
              throw common::InputError("rig demo --serve: give one preset or file and no --set (the page's sliders set the values)");
            return serve_demo(o->names.empty() ? "high_pour" : o->names[0], o->out, o->port, o->quiet);
          }};
}

}  // namespace rig_app
