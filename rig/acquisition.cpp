#include "rig/acquisition.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "common/random.hpp"
#include "common/units.hpp"
#include "sensors/signal.hpp"

namespace rig {

Acquisition::Acquisition(AcquisitionSpec spec, const sim::DemSystem& sys)
    : spec_(std::move(spec)), start_time_(static_cast<std::int64_t>(std::time(nullptr))) {
  for (const PathSensors& ps : spec_.paths) {
    int idx = -1;
    for (std::size_t w = 0; w < sys.walls().size(); ++w)
      if (sys.walls()[w].name == ps.path.wall) idx = static_cast<int>(w);
    if (idx < 0) throw common::InputError("sensors: load path '" + ps.path.name + "' reads wall '" + ps.path.wall + "', which the scene does not have");
    wall_index_.push_back(idx);
    recorders_.emplace_back(ps.path, spec_.sample_rate, spec_.filter);
    recorders_.back().reserve(planned_samples());
    recorders_.back().add_constant(0.0, spec_.pre_record);  // unloaded, while the lab tares
  }
  if (spec_.layers.count > 0) {
    for (std::size_t w = 0; w < sys.walls().size(); ++w)
      if (sys.walls()[w].name == spec_.layers.wall) layer_wall_ = static_cast<int>(w);
    if (layer_wall_ < 0 || sys.walls()[layer_wall_].tally.bin_force.size() != static_cast<std::size_t>(spec_.layers.count))
      throw common::InputError("sensors.layers: wall '" + spec_.layers.wall + "' has no height bins enabled");
  }
  layer_z_.assign(spec_.steps.size(), std::vector<double>(spec_.layers.count, 0.0));
  layer_normal_.assign(spec_.steps.size(), std::vector<double>(spec_.layers.count, 0.0));
  layer_time_.assign(spec_.steps.size(), 0.0);
  step_end_samples_.assign(spec_.steps.size(), -1);
}

void Acquisition::end_fill_step(int index) {
  if (index < 0 || index >= static_cast<int>(step_end_samples_.size())) return;
  std::size_t n = recorders_.empty() ? 0 : recorders_[0].samples();
  for (const auto& r : recorders_) n = std::min(n, r.samples());
  step_end_samples_[index] = static_cast<std::int64_t>(n);
}

void Acquisition::after_dem_step(const sim::DemSystem& sys) {
  const double dt = sys.last_timestep();
  for (std::size_t k = 0; k < recorders_.size(); ++k) recorders_[k].add_dem_step(sys.walls()[wall_index_[k]].tally.force.z, dt);
  if (layer_wall_ < 0) return;
  const double mid = sys.time() - 0.5 * dt;
  for (std::size_t s = 0; s < spec_.steps.size(); ++s) {
    if (mid < spec_.steps[s].average_from || mid >= spec_.steps[s].end) continue;
    const sim::WallTally& t = sys.walls()[layer_wall_].tally;
    for (int b = 0; b < spec_.layers.count; ++b) {
      layer_z_[s][b] += t.bin_force[b].z * dt;
      layer_normal_[s][b] += t.bin_normal_force[b] * dt;
    }
    layer_time_[s] += dt;
  }
}

void Acquisition::hold(const sim::DemSystem& sys, double duration) {
  if (!(duration > 0.0)) return;
  for (std::size_t k = 0; k < recorders_.size(); ++k) recorders_[k].add_constant(sys.walls()[wall_index_[k]].tally.force.z, duration);
  if (layer_wall_ < 0) return;
  const double t0 = sys.time(), t1 = t0 + duration;
  const sim::WallTally& t = sys.walls()[layer_wall_].tally;
  for (std::size_t s = 0; s < spec_.steps.size(); ++s) {
    const double overlap = std::min(t1, spec_.steps[s].end) - std::max(t0, spec_.steps[s].average_from);
    if (overlap <= 0.0) continue;
    for (int b = 0; b < spec_.layers.count; ++b) {
      layer_z_[s][b] += t.bin_force[b].z * overlap;
      layer_normal_[s][b] += t.bin_normal_force[b] * overlap;
    }
    layer_time_[s] += overlap;
  }
}

std::size_t Acquisition::planned_samples() const {
  return spec_.steps.empty() ? 0 : static_cast<std::size_t>(std::llround((spec_.pre_record + spec_.steps.back().end) * spec_.sample_rate));
}

std::string Acquisition::record_file(const std::string& dir, const std::string& path_name) {
  return dir + "/.record_" + path_name + ".f8";
}

void Acquisition::remove_record_files(const std::string& dir, const AcquisitionSpec& spec) {
  for (const PathSensors& ps : spec.paths) std::remove(record_file(dir, ps.path.name).c_str());
}

void Acquisition::record_to(const std::string& dir, bool resume) {
  for (std::size_t k = 0; k < recorders_.size(); ++k) recorders_[k].record_to(record_file(dir, spec_.paths[k].path.name), resume);
}

void Acquisition::end_record(double max_gap) {
  for (auto& r : recorders_) r.end_record(max_gap);
}

namespace {

// A path's gauge chains: its sensors' bridge, ADC and noise, each gauge with
// its own random stream (numbered on from the previous paths' gauges) and the
// rig's one mains.
void set_gauges(PathChannels& pc, const PathSensors& ps, const AcquisitionSpec& spec, std::uint64_t first_stream,
                const std::vector<double>& mains) {
  pc.gauges.resize(static_cast<std::size_t>(ps.gauges));
  for (std::size_t g = 0; g < pc.gauges.size(); ++g) {
    sensors::GaugeSpec& gs = pc.gauges[g].spec;
    gs = gauge_spec(ps);
    gs.name = ps.path.name + " gauge " + std::to_string(g + 1);
    pc.gauges[g].rng = common::Xoshiro256::stream(spec.seed, spec.realization, first_stream + g);
    gs.mains_phase = mains;
  }
}

// Per step and path, the sums over its window [from, to) of the lab value
// (shifted by its first value, for an exact spread) and of the DEM load; one
// pass over the record, which also counts the gauges' clipped samples and
// takes their tares.
struct Sums {
  double shift = 0.0, sum = 0.0, sum2 = 0.0, truth = 0.0;
  bool started = false;
};
std::vector<Sums> window_sums(AcquisitionResult& result, const std::vector<std::size_t>& from, const std::vector<std::size_t>& to) {
  const std::size_t steps = from.size(), paths = result.paths.size();
  std::vector<Sums> sums(steps * paths);
  RecordReader reader(result);
  std::vector<PathRecord> block;
  while (reader.next(block)) {
    const std::size_t b0 = reader.first_row(), b1 = b0 + block[0].truth_n.size();
    for (std::size_t q = 0; q < paths; ++q)
      for (std::size_t g = 0; g < block[q].gauges.size(); ++g) result.paths[q].gauges[g].clipped += block[q].gauges[g].clipped;
    for (std::size_t s = 0; s < steps; ++s) {
      const std::size_t i0 = std::max(from[s], b0), i1 = std::min(to[s], b1);
      for (std::size_t q = 0; q < paths && i0 < i1; ++q) {
        Sums& u = sums[s * paths + q];
        const PathRecord& rec = block[q];
        if (!u.started) { u.shift = rec.value_kg[i0 - b0]; u.started = true; }
        for (std::size_t i = i0; i < i1; ++i) {
          const double d = rec.value_kg[i - b0] - u.shift;
          u.sum += d;
          u.sum2 += d * d;
          u.truth += rec.truth_n[i - b0];
        }
      }
    }
  }
  for (std::size_t q = 0; q < paths; ++q)
    for (std::size_t g = 0; g < result.paths[q].gauges.size(); ++g)
      result.paths[q].gauges[g].tare_kg = reader.tare(q, g);  // the same for any reader of this record
  return sums;
}

}  // namespace

AcquisitionResult Acquisition::finish() const {
  AcquisitionResult result;
  result.start_time = start_time_;
  result.pre_record = spec_.pre_record;
  result.sample_rate = spec_.sample_rate;
  result.tare_samples = static_cast<std::size_t>(std::llround(spec_.tare * spec_.sample_rate));
  result.rows = recorders_.empty() ? 0 : recorders_[0].samples();
  for (const auto& r : recorders_) result.rows = std::min(result.rows, r.samples());
  // One mains for the whole rig, from its own stream: every gauge hears it.
  int harmonics = 0;
  for (const PathSensors& ps : spec_.paths) harmonics = std::max(harmonics, ps.noise.harmonics);
  const std::vector<double> mains =
      sensors::mains_phases(common::Xoshiro256::stream(spec_.seed, spec_.realization, 1000003), harmonics);
  std::uint64_t stream = 0;
  for (std::size_t k = 0; k < recorders_.size(); ++k) {
    PathChannels pc;
    pc.name = spec_.paths[k].path.name;
    pc.record = recorders_[k].record();
    pc.anti_aliasing = recorders_[k].anti_aliasing();
    set_gauges(pc, spec_.paths[k], spec_, stream, mains);
    stream += pc.gauges.size();
    result.paths.push_back(std::move(pc));
  }
  // Each step's window [a, e) in samples: its averaging window, cut at the
  // samples complete when the step ended.
  const std::size_t steps = spec_.steps.size(), paths = recorders_.size();
  std::vector<std::size_t> from(steps), to(steps);
  for (std::size_t s = 0; s < steps; ++s) {
    from[s] = result.sample_of(spec_.steps[s].average_from);
    to[s] = std::min(result.sample_of(spec_.steps[s].end), result.rows);
    if (step_end_samples_[s] >= 0) to[s] = std::min(to[s], static_cast<std::size_t>(step_end_samples_[s]));
  }
  const std::vector<Sums> sums = window_sums(result, from, to);
  for (std::size_t s = 0; s < steps; ++s) {
    StepSummary sum;
    sum.index = static_cast<int>(s) + 1;
    sum.window = spec_.steps[s];
    const std::size_t a = from[s], e = to[s];
    for (std::size_t q = 0; q < paths; ++q) {
      const Sums& u = sums[s * paths + q];
      const double n = e > a ? static_cast<double>(e - a) : 1.0;
      const double m = u.sum / n;
      sum.lab_mean_kg.push_back(e > a ? u.shift + m : 0.0);
      sum.lab_sd_kg.push_back(e > a + 1 ? std::sqrt(std::max(0.0, u.sum2 - n * m * m) / (n - 1)) : 0.0);
      sum.truth_mean_kg.push_back(u.truth / n / common::kGravity);
    }
    if (layer_wall_ >= 0 && layer_time_[s] > 0.0)
      for (int q = 0; q < spec_.layers.count; ++q) {
        sum.layer_z_force.push_back(layer_z_[s][q] / layer_time_[s]);
        sum.layer_normal_force.push_back(layer_normal_[s][q] / layer_time_[s]);
      }
    result.steps.push_back(sum);
  }
  return result;
}

void Acquisition::save(common::StateArchive& a, const std::string& pre) const {
  a.put_value(pre + "start_time", start_time_);
  a.put(pre + "step_end_samples", step_end_samples_);
  for (std::size_t k = 0; k < recorders_.size(); ++k) recorders_[k].save(a, pre + spec_.paths[k].path.name + "/");
  std::vector<double> lz, ln;
  for (const auto& v : layer_z_) lz.insert(lz.end(), v.begin(), v.end());
  for (const auto& v : layer_normal_) ln.insert(ln.end(), v.begin(), v.end());
  a.put(pre + "layer_z", lz);
  a.put(pre + "layer_normal", ln);
  a.put(pre + "layer_time", layer_time_);
}

void Acquisition::load(const common::StateArchive& a, const std::string& pre) {
  a.get_value(pre + "start_time", start_time_);
  a.get(pre + "step_end_samples", step_end_samples_);
  if (step_end_samples_.size() != spec_.steps.size())
    throw std::runtime_error("checkpoint: the record has another number of steps (a different experiment?)");
  for (std::size_t k = 0; k < recorders_.size(); ++k) {
    recorders_[k].reserve(planned_samples());
    recorders_[k].load(a, pre + spec_.paths[k].path.name + "/");
  }
  std::vector<double> lz, ln, lt;
  a.get(pre + "layer_z", lz);
  a.get(pre + "layer_normal", ln);
  a.get(pre + "layer_time", lt);
  const std::size_t steps = spec_.steps.size(), layers = static_cast<std::size_t>(std::max(0, spec_.layers.count));
  if (lt.size() != steps || lz.size() != steps * layers || ln.size() != steps * layers)
    throw std::runtime_error("checkpoint: layer record has the wrong shape (a different experiment?)");
  for (std::size_t s = 0; s < steps; ++s) {
    layer_z_[s].assign(lz.begin() + s * layers, lz.begin() + (s + 1) * layers);
    layer_normal_[s].assign(ln.begin() + s * layers, ln.begin() + (s + 1) * layers);
  }
  layer_time_ = lt;
}

}  // namespace rig
