#include "protocols/experiment_checks.hpp"

#include <cmath>
#include <sstream>
#include <tuple>

#include "common/units.hpp"
#include "common/yaml_reader.hpp"
#include "protocols/hopper.hpp"
#include "protocols/run_cost.hpp"
#include "sim/timestep.hpp"
#include "sim/wide_law.hpp"

namespace protocols {

namespace {

// The bound for the experiment's smallest grain at the largest release speed.
sim::TimestepBound experiment_bound(const Experiment& e) {
  const int pm = e.materials.find(e.particle_material);
  const std::vector<int> walls = {e.materials.find(e.tube.tube_contact_material()), e.materials.find(e.tube.base_material)};
  const double drop = e.protocol.pour_height_above_surface ? std::max(*e.protocol.pour_height_above_surface, e.protocol.release_height)
                                                           : e.protocol.release_height;
  const double v = std::sqrt(2 * common::kGravity * drop) + HopperStream(e.hopper, e.particle_diameter, e.flux(), e.protocol.radial_velocity).largest_speed();
  const double smallest = 0.5 * (e.particle_diameter - 2.0 * e.particle_diameter_sd);
  return sim::timestep_bound(e.materials, {{pm, smallest}}, walls, v);
}

// "SOURCE: KEY: VALUE s VERB the stable bound B s (set by the ...)": one
// wording for the refusal of a fixed step and the warning on an adaptive cap.
std::string beyond_bound(const Experiment& e, const char* key, double value, const char* verb,
                         const sim::TimestepBound& b) {
  std::ostringstream os;
  os << e.source << ": " << key << ": " << value << " s " << verb << " the stable bound " << b.stable
     << " s (set by the " << b.limiting << ")";
  return os.str();
}

}  // namespace

double experiment_stable_timestep(const Experiment& e) { return experiment_bound(e).stable; }

Numerics resolve_numerics(const Experiment& e, int team) {
  Numerics n;
  n.timestep = experiment_timestep(e);
  n.stable_bound = experiment_stable_timestep(e);
  n.adaptive = e.shortcuts.dem.adaptive_timestep;
  n.timestep_cap = e.shortcuts.dem.max_timestep.value_or(n.stable_bound);
  n.law = e.law;
  const sim::ContactKernel kernel = sim::contact_kernel();
  n.kernel_lanes = kernel.lanes;
  n.kernel_target = kernel.target;
  n.team = team;
  return n;
}

std::string Numerics::text() const {
  std::ostringstream o;
  o.precision(6);
  o << "dt " << timestep << " s (stable bound " << stable_bound << " s";
  if (adaptive) o << ", adaptive up to " << timestep_cap << " s";
  o << "); law " << sim::contact_law_name(law) << ", ";
  if (kernel_lanes > 0) o << kernel_lanes << " contacts at a time (" << kernel_target << ")";
  else o << "one contact at a time";
  o << "; team of " << team;
  return o.str();
}

std::vector<std::string> experiment_warnings(const Experiment& e) {
  std::vector<std::string> out;
  const sim::TimestepBound b = experiment_bound(e);
  const double cap = e.shortcuts.dem.max_timestep.value_or(b.stable);
  if (e.shortcuts.dem.adaptive_timestep && cap > b.stable) {
    // Allowed on purpose (the benchmark measures it), but then only the
    // adaptive step's oscillation and Hertz bounds keep the run stable.
    out.push_back(beyond_bound(e, "shortcuts.max_timestep", cap, "is above", b) +
                  "; the adaptive step may then exceed the bound, kept stable only by "
                  "shortcuts.oscillation_fraction and shortcuts.hertz_fraction; without it (or 0) the cap is the stable bound");
  }
  // SI units throughout: a tube or a grain measured in millimetres by mistake
  // validates (its numbers are consistent), so a size no rig has is said.
  for (const auto& [key, value, largest] : {std::tuple<const char*, double, double>{"tube.diameter", e.tube.tube_diameter, 0.5},
                                            {"tube.length", e.tube.tube_length, 5.0},
                                            {"particles.diameter", e.particle_diameter, 0.05}})
    if (value > largest) {
      std::ostringstream os;
      os << e.source << ": " << key << ": " << value << " m is larger than any such rig (" << largest
         << " m); lengths are in metres (millimetres by mistake?)";
      out.push_back(os.str());
    }
  if (e.protocol.pour_height_above_surface) {
    // The surface before each pour at a packing of 0.6 (about where the
    // paper's beds settle): where the release would rise above the tube.
    const double area = 0.25 * M_PI * e.tube.tube_diameter * e.tube.tube_diameter;
    const double density = e.materials.material(e.materials.find(e.particle_material)).density;
    const double per_step = e.step_mass() / (0.6 * density * area), h = *e.protocol.pour_height_above_surface;
    const double top = e.tube.gap + e.tube.tube_length - e.particle_diameter;
    for (int k = 0; k < e.step_count(); ++k)
      if (k * per_step + h > top) {
        std::ostringstream os;
        os << e.source << ": protocol.pour_height_above_surface: " << h << " m above the surface cannot be kept from step " << k + 1
           << " of " << e.step_count() << " (the surface then near " << k * per_step << " m at a packing of 0.6): the release is held "
           << "at the tube's top (" << top << " m), so the drop shrinks; steps.csv gives each step's release_height_m. A longer "
           << "tube.length keeps it";
        out.push_back(os.str());
        break;
      }
  }
  // A flux the hopper cannot deliver: the emulated hopper pours it anyway.
  if (e.protocol.flux) {
    const double can = beverloo_flux(e.hopper, e.particle_diameter);
    if (*e.protocol.flux > 1.5 * can) {
      std::ostringstream os;
      os << e.source << ": protocol.flux: " << *e.protocol.flux << " kg/s is more than the hopper can deliver (Beverloo: " << can
         << " kg/s through its " << 1e3 * e.hopper.outlet_diameter << " mm outlet); the emulation pours it anyway. A wider "
         << "hopper.outlet_diameter gives a flux a rig could have";
      out.push_back(os.str());
    }
  }
  // A run far dearer than the reference (a stiff material's short time step,
  // fine grains): said with its expected time before it starts.
  {
    struct Reference {
      double seconds, timestep;
    };
    static const Reference reference = [] {
      const Experiment r = load_experiment_text(reference_experiment_yaml(), reference_experiment_name(), {});
      return Reference{estimate_run_cost(r).seconds, experiment_timestep(r)};
    }();
    const double expected = estimate_run_cost(e).seconds * e.realizations;
    if (reference.seconds > 0.0 && expected > 10.0 * reference.seconds) {
      std::ostringstream os;
      os.precision(3);
      os << e.source << ": the run is expected to take " << expected / reference.seconds << " times the reference's ("
         << expected / 3600.0 << " CPU-hours on the calibration machine; `rig sweep --estimate` scales to this one): "
         << e.step_count() * e.grains_per_step() << " grains, a time step of " << experiment_timestep(e) << " s against the "
         << "reference's " << reference.timestep << " s";
      out.push_back(os.str());
    }
  }
  return out;
}

double experiment_timestep(const Experiment& e) {
  const sim::TimestepBound b = experiment_bound(e);
  if (e.timestep && *e.timestep > b.stable) {
    throw common::InputError(beyond_bound(e, "numerics.timestep", *e.timestep, "exceeds", b));
  }
  return e.timestep ? *e.timestep : b.recommended;
}

}  // namespace protocols
