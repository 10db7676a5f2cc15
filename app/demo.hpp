// rig demo: a small filling run recorded for the browser page (web/): the
// grains' positions, speeds and contact forces about 30 times per simulated
// second, and the wall and base traces (gauge reading and DEM truth) at the
// acquisition's rate, packed as JSON with one base64 block of binary arrays.
//
// The block holds, little-endian, one after the other (offsets in the JSON):
//   frame_time   float64[frames]         s (DEM time, 0 = the first pour)
//   frame_start  uint32[frames + 1]      first grain of each frame in the grain arrays
//   position     float32[grains x 3]     m, x y z of each grain of each frame (by grain id)
//   radius       float32[grains]         m
//   speed        float32[grains]         m/s
//   force        float32[grains]         N, the contact force (total less weight)
//   wall_gauge, wall_truth, base_gauge, base_truth   float32[samples]  kg, from the record's start
#pragma once
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "protocols/experiment.hpp"

namespace rig_app {

struct DemoRun {
  std::string name, json;  // the preset's name; the record as JSON (see above)
  double run_seconds = 0.0;
};

// The longest demo a page is for: the scene's expected run time on one core
// (protocols/run_cost.hpp) and its grains; larger scenes belong to rig run.
inline constexpr double kDemoMaxSeconds = 120.0;
inline constexpr double kDemoMaxGrains = 3000.0;
// Refuses (common::InputError) a scene too large for a demo, naming rig run.
void check_demo_size(const protocols::Experiment& e, const std::string& source);

// Runs one realization on one thread and records it. `progress` gets the
// fraction done; `cancel`, when set, stops the run (DemoCancelled).
struct DemoCancelled {};
DemoRun record_demo(const protocols::Experiment& e, const std::string& name,
                    const std::function<void(double)>& progress = {}, const std::atomic<bool>* cancel = nullptr);

// The page: the bundled viewer (three.js and web/src, built by web/build)
// with the runs in it; `live` makes it ask the server for new runs.
// The page; `live_preset` (live mode) is a JSON object of the preset's
// slider values (pour_height, wall_friction, restitution, flux; SI units).
std::string demo_page(const std::vector<DemoRun>& runs, bool live, const std::string& live_preset = "null");
// True when this binary was built with the viewer (esbuild and web/node_modules present).
bool demo_page_built();

// A string as a JSON string literal (quotes, backslashes and control characters escaped).
std::string json_string(const std::string& s);

// A preset name (examples/demo/NAME.yaml) or a file, loaded as an experiment.
protocols::Experiment load_demo(const std::string& preset_or_file, const std::vector<std::string>& overrides,
                                std::string* name = nullptr);
std::vector<std::string> demo_presets();

// rig demo PRESET... --out DIR: runs the presets or files (side by side, one
// thread each) and writes DIR/demo.html; no names: high_pour and low_pour.
int demo_command(std::vector<std::string> names, const std::string& out_dir, const std::vector<std::string>& overrides,
                 bool quiet);

// rig demo --serve: the live page on http://127.0.0.1:PORT/, rerunning `preset`
// with the page's sliders; files under `dir` are served too, nothing outside
// it. Returns at Ctrl-C.
int serve_demo(const std::string& preset, const std::string& dir, int port, bool quiet);

}  // namespace rig_app
