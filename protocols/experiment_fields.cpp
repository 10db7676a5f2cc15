// The experiment file's own sections, one line per key (the tube, base,
// hopper and sensors tables live next to their structs in rig/ and here).
#include "protocols/experiment.hpp"

namespace protocols {

using common::Range;
using common::non_negative;
using common::positive;

const common::Section<Experiment>& experiment_fields() {
  static const auto table = [] {
    common::Section<Experiment> t("experiment", "What names the run.");
    t.text("name", &Experiment::name, "names the run in its outputs");
    return t;
  }();
  return table;
}

const common::Section<Experiment>& particle_fields() {
  static const auto table = [] {
    common::Section<Experiment> t("particles", "The grains poured.");
    t.number("diameter", &Experiment::particle_diameter, positive("m"), "mean diameter (below the tube's)").required();
    t.number("diameter_sd", &Experiment::particle_diameter_sd, non_negative("m"),
             "normal size spread, cut at 2 sd (below a quarter of the diameter); 0: one size");
    t.text("material", &Experiment::particle_material, "the grains' material");
    return t;
  }();
  return table;
}

const common::Section<ProtocolSpec>& protocol_fields() {
  static const auto table = [] {
    common::Section<ProtocolSpec> t("protocol", "The filling protocol: fixed masses poured step by step, each followed by a wait.");
    t.integer("steps", &ProtocolSpec::steps, 1, 1000, "filling steps");
    t.optional_number("step_mass", &ProtocolSpec::step_mass, positive("kg"), "0.050 (D / 52 mm)^2", "poured per step");
    t.optional_number("loaded_mass", &ProtocolSpec::loaded_mass, positive("kg"), "steps x step_mass",
                      "the whole fill; if given, steps = ceil(loaded_mass / step_mass)");
    t.number("waiting_time", &ProtocolSpec::waiting_time, positive("s"), "after each pour");
    t.number("averaging_window", &ProtocolSpec::averaging_window, positive("s"),
             "the step's value is the mean of its last this many seconds (within the waiting time)");
    t.optional_number("flux", &ProtocolSpec::flux, positive("kg/s"), "the hopper's Beverloo flux", "mass flux of the pour");
    t.number("release_height", &ProtocolSpec::release_height, positive("m"), "above the base (within the tube)");
    t.optional_number("pour_height_above_surface", &ProtocolSpec::pour_height_above_surface, positive("m"),
                      "release at release_height", "release this far above the bed's free surface instead");
    t.number("radial_velocity", &ProtocolSpec::radial_velocity, non_negative("m/s"), "random radial release speed");
    return t;
  }();
  return table;
}

const common::Section<Experiment>& run_fields() {
  static const auto table = [] {
    common::Section<Experiment> t("", "Top-level keys.");
    t.integer("realizations", &Experiment::realizations, 1, 1000, "independent repeats, each with its own seed");
    t.integer("seed", &Experiment::seed, 0, 1LL << 62, "the first realization's random streams");
    return t;
  }();
  return table;
}

const common::Section<Experiment>& numerics_fields() {
  static const auto table = [] {
    common::Section<Experiment> t("numerics", "The DEM's numerics.");
    t.optional_number("timestep", &Experiment::timestep, positive("s"), "the automatic bound",
                      "a fixed time step (larger than the stable bound is refused)");
    t.choice("contact_law", &Experiment::law, sim::contact_law_names(),
             "liggghts: LIGGGHTS 3.8's Hertz-Mindlin; corrected: its tangential damping corrected");
    t.number("max_overlap", &Experiment::max_overlap, Range{0.0, 0.5, true, false, "of the radius"},
             "the overlap guard stops a run past this");
    t.number("energy_tolerance", &Experiment::energy_tolerance, Range{0.0, 10.0, true, false, ""},
             "the energy guard: allowed rise, as a fraction of kinetic plus elastic energy");
    return t;
  }();
  return table;
}

const common::Section<Experiment>& output_fields() {
  static const auto table = [] {
    common::Section<Experiment> t("outputs", "What a run writes besides its steps and acquisition.");
    t.number("snapshot_interval", &Experiment::snapshot_interval, non_negative("s"), "between ParaView snapshots; 0: none");
    return t;
  }();
  return table;
}

const common::Section<ShortcutSpec>& shortcut_fields() {
  static const auto table = [] {
    using S = ShortcutSpec;
    const Range share{0.0, 1.0, true, false, ""};
    common::Section<S> t("shortcuts", "The speed shortcuts (all but sleeping on; `--brute-force` turns them all off). "
                                      "Their errors are in docs/performance.md.");
    t.flag("quiet_fast_forward", &S::quiet_fast_forward, "stop the DEM once the bed is at rest; the rig records the rest");
    t.number("quiet_speed", &S::quiet_speed, positive("m/s"), "at rest: every grain slower than this ...");
    t.number("quiet_force_change", &S::quiet_force_change, share, "... wall and base forces within this share of M g ...");
    t.number("quiet_confirmation", &S::quiet_confirmation, positive("s"), "... for this long");
    t.flag("check_fast_forward", &S::check_fast_forward, "detect quiet but integrate anyway; steps.csv reports the difference");
    t.flag("sleeping", [](S& s) -> bool& { return s.dem.sleeping; },
           "settled grains are not integrated (it biased the wall force: off)");
    t.number("sleep_speed", [](S& s) -> double& { return s.dem.sleep_speed; }, positive("m/s"), "a grain sleeps below this ...");
    t.number("sleep_acceleration", [](S& s) -> double& { return s.dem.sleep_acceleration; }, positive("g"),
             "... with a net force below this many times its weight ...");
    t.number("sleep_time", [](S& s) -> double& { return s.dem.sleep_time; }, positive("s"), "... for this long");
    t.number("wake_force", [](S& s) -> double& { return s.dem.wake_force; }, share,
             "a contact force change of this share of its weight wakes it");
    t.number("deep_bed_depth", &S::deep_bed_depth, non_negative("m"),
             "while a step pours, the sleeping bed deeper than this stays asleep; 0: off");
    t.flag("ballistic", [](S& s) -> bool& { return s.dem.ballistic; }, "falling grains far from everything fly on their parabola");
    t.flag("adaptive_timestep", [](S& s) -> bool& { return s.dem.adaptive_timestep; },
           "dt from the stiffest contact and the fastest grain ...");
    t.optional_number("max_timestep", [](S& s) -> std::optional<double>& { return s.dem.max_timestep; }, non_negative("s"),
                      "the stable bound", "... never above this (0: the stable bound)", true);
    t.number("oscillation_fraction", [](S& s) -> double& { return s.dem.oscillation_fraction; }, share,
             "dt at most this over the stiffest contact's frequency");
    t.number("hertz_fraction", [](S& s) -> double& { return s.dem.hertz_fraction; }, share,
             "dt at most this share of the fastest impact's Hertz time");
    return t;
  }();
  return table;
}

}  // namespace protocols
