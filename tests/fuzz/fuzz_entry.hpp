// One entry point per input kind, shared by the fuzz targets and by the
// regression test that replays the committed corpus of malformed inputs
// (tests/data/malformed/<kind>/), so both hold every input to one contract.
#pragma once
#include <cstdio>
#include <exception>
#include <string>

#include "common/yaml_reader.hpp"
#include "lab_formats/lvm.hpp"
#include "protocols/experiment.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"
#include "rig/acquisition.hpp"
#include "sim/scene.hpp"

namespace rigfuzz {

enum class Outcome { Accepted, Refused, Defect };

// kind: "experiment", "scene", "lvm" (LabVIEW) or "csv" (catman CSV). `message` receives the refusal or
// the defect's description.
inline Outcome feed(const std::string& kind, const std::string& text, std::string* message = nullptr) {
  const std::string name = "fuzz." + kind;
  auto say = [&](const std::string& m) { if (message) *message = m; };
  try {
    if (kind == "experiment") {
      const protocols::Experiment e = protocols::load_experiment_text(text, name);
      (void)protocols::resolved_yaml(e);          // what a run would write
      (void)protocols::experiment_timestep(e);    // and the step it would take
    } else if (kind == "scene") {
      const sim::Scene s = sim::load_scene_text(text, name, {"sensors"});  // as rig run reads a scene
      const auto sensors = s.other_sections.find("sensors");
      if (sensors != s.other_sections.end()) (void)rig::read_acquisition(common::YamlReader(name), sensors->second);
    } else if (kind == "lvm") {
      (void)formats::parse_lvm(text, name);
    } else if (kind == "csv") {
      (void)formats::parse_catman_csv(text, name);
    } else {
      say("unknown input kind " + kind);
      return Outcome::Defect;
    }
    return Outcome::Accepted;
  } catch (const common::InputError& e) {
    say(e.what());
    return Outcome::Refused;
  } catch (const formats::LvmError& e) {
    say(e.what());
    return Outcome::Refused;
  } catch (const std::exception& e) {
    say(std::string("unexpected exception: ") + e.what());
    std::fprintf(stderr, "defect: %s input raised an unexpected exception: %s\n", kind.c_str(), e.what());
    return Outcome::Defect;
  }
}

}  // namespace rigfuzz
