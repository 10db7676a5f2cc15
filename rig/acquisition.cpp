#include "rig/acquisition.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <span>
#include <stdexcept>

#include "common/random.hpp"
#include "common/units.hpp"
#include "sensors/signal.hpp"

namespace rig {

AcquisitionSpec default_acquisition() {
  AcquisitionSpec a;
  PathSensors wall;
  wall.path.name = "wall";
  wall.path.wall = "tube";
  wall.path.sign = +1.0;  // F_w,z: positive when the grains push the tube up
  wall.path.mount = {40.0, 0.05, 0.4};
  wall.resolution_kg = 0.001;
  PathSensors base;
  base.path.name = "base";
  base.path.wall = "base";
  base.path.sign = -1.0;  // the base is loaded downwards
  base.path.mount = {80.0, 0.05, 1.0};
  base.resolution_kg = 0.0023;
  a.paths = {wall, base};
  return a;
}

AcquisitionSpec read_acquisition(const common::YamlReader& r, const YAML::Node& node) {
  AcquisitionSpec a = default_acquisition();
  if (!node.IsDefined()) return a;
  const std::string p = "sensors";
  r.check_keys(node, p, {"sample_rate", "seed", "realization", "pre_record", "tare", "decimal_separator", "paths",
                         "steps", "layers"});
  a.sample_rate = r.number(node, "sample_rate", p, common::positive("Hz"), a.sample_rate);
  if (node["seed"].IsDefined()) a.seed = static_cast<std::uint64_t>(r.integer(node["seed"], p + ".seed", 0, 1LL << 62));
  if (node["realization"].IsDefined())
    a.realization = static_cast<std::uint64_t>(r.integer(node["realization"], p + ".realization", 0, 1 << 30));
  a.pre_record = r.number(node, "pre_record", p, common::non_negative("s"), a.pre_record);
  a.tare = r.number(node, "tare", p, common::non_negative("s"), a.tare);
  if (a.tare > a.pre_record) r.fail(node, p + ".tare", "the tare window must lie within the unloaded pre-record");
  if (node["decimal_separator"].IsDefined()) {
    const std::string d = r.string(node["decimal_separator"], p + ".decimal_separator");
    if (d != "," && d != ".") r.fail(node["decimal_separator"], p + ".decimal_separator", "allowed: ',' or '.'");
    a.decimal_separator = d[0];
  }
  if (node["paths"].IsDefined()) {
    r.expect_sequence(node["paths"], p + ".paths");
    std::vector<PathSensors> paths;
    for (std::size_t k = 0; k < node["paths"].size(); ++k) {
      const YAML::Node n = node["paths"][k];
      const std::string q = p + ".paths[" + std::to_string(k) + "]";
      r.check_keys(n, q, {"name", "wall", "direction", "resolution", "natural_frequency", "damping_ratio",
                          "effective_mass", "noise"});
      const std::string name = r.string(r.require(n, "name", q), q + ".name");
      PathSensors ps = name == "base" ? a.paths[1] : a.paths[0];
      ps.path.name = name;
      ps.path.wall = r.string(r.require(n, "wall", q), q + ".wall");
      if (n["direction"].IsDefined()) {
        const std::string d = r.string(n["direction"], q + ".direction");
        if (d != "up" && d != "down") r.fail(n["direction"], q + ".direction", "allowed: up (load = F_z) or down (load = -F_z)");
        ps.path.sign = d == "up" ? 1.0 : -1.0;
      }
      ps.resolution_kg = r.number(n, "resolution", q, common::non_negative("kg"), ps.resolution_kg);
      ps.path.mount.natural_frequency = r.number(n, "natural_frequency", q, common::positive("Hz"), ps.path.mount.natural_frequency);
      common::Range zeta;
      zeta.lo = 0.0; zeta.lo_open = false; zeta.hi = 1.0; zeta.hi_open = true; zeta.unit = "";
      ps.path.mount.damping_ratio = r.number(n, "damping_ratio", q, zeta, ps.path.mount.damping_ratio);
      ps.path.mount.effective_mass = r.number(n, "effective_mass", q, common::positive("kg"), ps.path.mount.effective_mass);
      if (n["noise"].IsDefined()) {
        // The spectrum of each gauge's noise (its level is `resolution`), as rig calibrate writes it.
        const YAML::Node z = n["noise"];
        const std::string qn = q + ".noise";
        r.expect_map(z, qn);
        r.check_keys(z, qn, {"white_share", "pink_share", "hum_share", "mains_hz", "harmonics", "drift_per_second"});
        sensors::NoiseSpec& ns = ps.noise;
        ns.white_share = r.number(z, "white_share", qn, common::non_negative(""), ns.white_share);
        ns.pink_share = r.number(z, "pink_share", qn, common::non_negative(""), ns.pink_share);
        ns.hum_share = r.number(z, "hum_share", qn, common::non_negative(""), ns.hum_share);
        if (!(ns.white_share + ns.pink_share + ns.hum_share > 0.0)) r.fail(z, qn, "the shares must not all be zero");
        ns.mains_hz = r.number(z, "mains_hz", qn, common::positive("Hz"), ns.mains_hz);
        if (z["harmonics"].IsDefined()) ns.harmonics = static_cast<int>(r.integer(z["harmonics"], qn + ".harmonics", 0, 20));
        // Given in kg/s of mass-force per gauge; the chain works in N.
        common::Range any;
        any.unit = "kg/s";
        ns.drift_per_second =
            common::kGravity * r.number(z, "drift_per_second", qn, any, ns.drift_per_second / common::kGravity);
      }
      for (const PathSensors& other : paths)
        if (other.path.name == ps.path.name) r.fail(n["name"], q + ".name", "'" + name + "' names another load path too; each needs its own name");
      if (name.empty() || name.find_first_of("/\\") != std::string::npos)
        r.fail(n["name"], q + ".name", "a load path's name must be non-empty and without '/' or '\\' (it names files and HDF5 groups)");
      paths.push_back(ps);
    }
    a.paths = paths;
  }
  if (node["steps"].IsDefined()) {
    r.expect_sequence(node["steps"], p + ".steps");
    double previous_end = 0.0;
    for (std::size_t k = 0; k < node["steps"].size(); ++k) {
      const YAML::Node n = node["steps"][k];
      const std::string q = p + ".steps[" + std::to_string(k) + "]";
      r.check_keys(n, q, {"start", "average_from", "end"});
      StepWindow w;
      w.start = r.number(r.require(n, "start", q), q + ".start", common::non_negative("s"));
      w.average_from = r.number(r.require(n, "average_from", q), q + ".average_from", common::non_negative("s"));
      w.end = r.number(r.require(n, "end", q), q + ".end", common::positive("s"));
      if (!(w.start >= previous_end && w.average_from >= w.start && w.end > w.average_from))
        r.fail(n, q, "need previous end <= start <= average_from < end");
      previous_end = w.end;
      a.steps.push_back(w);
    }
  }
  if (node["layers"].IsDefined()) {
    const YAML::Node n = node["layers"];
    const std::string q = p + ".layers";
    r.check_keys(n, q, {"wall", "thickness", "count"});
    if (n["wall"].IsDefined()) a.layers.wall = r.string(n["wall"], q + ".wall");
    a.layers.thickness = r.number(r.require(n, "thickness", q), q + ".thickness", common::positive("m"));
    a.layers.count = static_cast<int>(r.integer(r.require(n, "count", q), q + ".count", 1, 100000));
  }
  return a;
}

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

void Acquisition::end_step(int index) {
  if (index < 0 || index >= static_cast<int>(step_end_samples_.size())) return;
  std::size_t n = recorders_.empty() ? 0 : recorders_[0].samples();
  for (const auto& r : recorders_) n = std::min(n, r.samples());
  step_end_samples_[index] = static_cast<std::int64_t>(n);
}

std::size_t AcquisitionResult::sample_of(double dem_time) const {
  return static_cast<std::size_t>(std::llround((pre_record + dem_time) * sample_rate));
}

void Acquisition::after_step(const sim::DemSystem& sys) {
  const double dt = sys.last_timestep();
  for (std::size_t k = 0; k < recorders_.size(); ++k) recorders_[k].add_step(sys.walls()[wall_index_[k]].tally.force.z, dt);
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

RecordReader::RecordReader(const AcquisitionResult& r, std::size_t block_rows)
    : result_(r), block_(std::max<std::size_t>(1, block_rows)), rows_(r.rows) {
  for (const PathChannels& pc : r.paths)
    for (int g = 0; g < 2; ++g) chains_.emplace_back(pc.gauge[g], r.sample_rate, pc.anti_aliasing, pc.rng[g]);
  // Taring, as the lab zeroes its channels: the mean of each gauge's first
  // tare_samples values, from a copy of its chain.
  tare_.assign(chains_.size(), 0.0);
  const std::size_t nt = std::min(r.tare_samples, rows_);
  if (nt == 0) return;
  std::vector<double> half(nt), value(nt);
  std::vector<std::int32_t> code(nt);
  for (std::size_t q = 0; q < r.paths.size(); ++q) {
    raw_.resize(nt * LoadPathRecorder::kColumns);
    r.paths[q].record->read(0, nt, raw_.data());
    for (std::size_t i = 0; i < nt; ++i) half[i] = 0.5 * raw_[i * LoadPathRecorder::kColumns + LoadPathRecorder::kFiltered];
    for (int g = 0; g < 2; ++g) {
      sensors::GaugeChain copy = chains_[2 * q + g];
      copy.process(half, code, value);
      tare_[2 * q + g] = sensors::mean(value, 0, nt);
    }
  }
}

bool RecordReader::next(std::vector<PathRecord>& out) {
  if (next_ >= rows_) return false;
  const std::size_t m = std::min(block_, rows_ - next_);
  constexpr int w = LoadPathRecorder::kColumns;
  out.resize(result_.paths.size());
  half_.resize(m);
  raw_.resize(m * w);
  for (std::size_t q = 0; q < result_.paths.size(); ++q) {
    const PathChannels& pc = result_.paths[q];
    PathRecord& rec = out[q];
    rec.name = pc.name;
    pc.record->read(next_, m, raw_.data());
    rec.truth_n.resize(m);
    rec.mount_n.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      rec.truth_n[i] = raw_[i * w + LoadPathRecorder::kTruth];
      rec.mount_n[i] = raw_[i * w + LoadPathRecorder::kMount];
      // Symmetric mount: each gauge carries half the load and is calibrated for it.
      half_[i] = 0.5 * raw_[i * w + LoadPathRecorder::kFiltered];
    }
    for (int g = 0; g < 2; ++g) {
      sensors::GaugeChain& chain = chains_[2 * q + g];
      sensors::GaugeRecord& gr = rec.gauge[g];
      gr.code.resize(m);
      gr.value.resize(m);
      const std::size_t clipped_before = chain.clipped();
      chain.process(half_, gr.code, gr.value);
      gr.clipped = chain.clipped() - clipped_before;
      gr.tare = tare_[2 * q + g];
      for (double& v : gr.value) v -= gr.tare;
    }
    rec.value_kg.resize(m);
    for (std::size_t i = 0; i < m; ++i) rec.value_kg[i] = rec.gauge[0].value[i] + rec.gauge[1].value[i];
  }
  first_ = next_;
  next_ += m;
  return true;
}

void Acquisition::end_record(double max_gap) {
  for (auto& r : recorders_) r.end_record(max_gap);
}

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
  for (std::size_t k = 0; k < recorders_.size(); ++k) {
    const PathSensors& ps = spec_.paths[k];
    PathChannels pc;
    pc.name = ps.path.name;
    pc.record = recorders_[k].record();
    pc.anti_aliasing = recorders_[k].anti_aliasing();
    for (int g = 0; g < 2; ++g) {
      sensors::GaugeSpec& gs = pc.gauge[g];
      gs.name = ps.path.name + " gauge " + std::to_string(g + 1);
      gs.bridge = ps.bridge;
      gs.adc = ps.adc;
      gs.noise = ps.noise;
      // Path value = g1 + g2 with independent noise: each gauge gets resolution / sqrt(2).
      gs.noise.sigma = ps.resolution_kg * common::kGravity / std::sqrt(2.0);
      pc.rng[g] = common::Xoshiro256::stream(spec_.seed, spec_.realization, 2 * k + g);
      gs.mains_phase = mains;
    }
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
  // One pass over the record: per step and path the sums of the lab value
  // (shifted by its first value, for an exact spread) and of the DEM load.
  struct Sums { double shift = 0.0, sum = 0.0, sum2 = 0.0, truth = 0.0; bool started = false; };
  std::vector<Sums> sums(steps * paths);
  RecordReader reader(result);
  std::vector<PathRecord> block;
  while (reader.next(block)) {
    const std::size_t b0 = reader.first_row(), b1 = b0 + block[0].truth_n.size();
    for (std::size_t q = 0; q < paths; ++q)
      for (int g = 0; g < 2; ++g) result.paths[q].clipped[g] += block[q].gauge[g].clipped;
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
    for (int g = 0; g < 2; ++g) result.paths[q].tare_kg[g] = reader.tare(q, g);  // the same for any reader of this record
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
    if (layer_wall_ >= 0 && layer_time_[s] > 0.0) {
      for (int q = 0; q < spec_.layers.count; ++q) {
        sum.layer_z_force.push_back(layer_z_[s][q] / layer_time_[s]);
        sum.layer_normal_force.push_back(layer_normal_[s][q] / layer_time_[s]);
      }
    }
    result.steps.push_back(sum);
  }
  return result;
}

void Acquisition::write(const std::string& dir, const AcquisitionSpec& spec, const AcquisitionResult& result) {
  const std::size_t rows = result.rows;
  // Only the marked rows carry a comment.
  std::map<std::size_t, std::string> comments;
  auto mark = [&](std::size_t i, const std::string& text) {
    if (i >= rows) return;
    std::string& c = comments[i];
    c = c.empty() ? text : c + "; " + text;
  };
  char buf[160];
  std::snprintf(buf, sizeof buf, "record starts unloaded; channels tared over the first %g s", spec.tare);
  mark(0, buf);
  mark(result.sample_of(0.0), "DEM starts");
  // The step channel: the step index inside [start, end) of each step.
  std::vector<std::pair<std::size_t, std::size_t>> step_rows;
  for (const StepSummary& s : result.steps) {
    const std::size_t a = result.sample_of(s.window.start), b = result.sample_of(s.window.end);
    step_rows.emplace_back(a, b);
    mark(a, "step " + std::to_string(s.index) + ": pour starts");
    std::snprintf(buf, sizeof buf, "step %d: averaging window (%g s) starts", s.index, s.window.end - s.window.average_from);
    mark(result.sample_of(s.window.average_from), buf);
    mark(b - 1, "step " + std::to_string(s.index) + ": ends");
  }
  formats::LvmColumns t;
  t.rate_hz = spec.sample_rate;
  for (const PathChannels& r : result.paths) {
    for (int g = 0; g < 2; ++g) {
      t.names.push_back(rows == 0 ? r.name : r.name + " gauge " + std::to_string(g + 1));
      t.units.push_back("kg");
    }
    t.names.push_back(r.name);
    t.units.push_back("kg");
  }
  if (!result.steps.empty()) {
    t.names.push_back("step");
    t.units.push_back("-");
  }
  t.comments = std::move(comments);
  formats::LvmWriteOptions lo;
  lo.decimal_separator = spec.decimal_separator;
  {  // the record's start, as LabVIEW stamps it (local time)
    // When the record started (the realization's start; now if not set).
    const std::time_t now = result.start_time > 0 ? static_cast<std::time_t>(result.start_time) : std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    char tb[64];
    std::strftime(tb, sizeof tb, "%Y/%m/%d", &tm);
    lo.date = tb;
    std::strftime(tb, sizeof tb, "%H:%M:%S", &tm);
    lo.time = std::string(tb) + spec.decimal_separator + "000000";
  }
  formats::CsvOptions co;
  co.separator = spec.csv_separator;
  co.decimal_separator = spec.decimal_separator;
  formats::RecordWriter lvm(formats::RecordWriter::Format::Lvm, dir + "/acquisition.lvm", nullptr, t, rows, lo, co);
  formats::RecordWriter csv(formats::RecordWriter::Format::CatmanCsv, dir + "/acquisition.csv", nullptr, t, rows, lo, co);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> truth_file(std::fopen((dir + "/truth.csv").c_str(), "w"), std::fclose);
  std::FILE* f = truth_file.get();
  if (!f) throw std::runtime_error("cannot write " + dir + "/truth.csv" + " (" + std::strerror(errno) + ")");
  std::fprintf(f, "time");
  for (const PathChannels& r : result.paths) std::fprintf(f, ",%s_N,%s_kg", r.name.c_str(), r.name.c_str());
  std::fprintf(f, "\n");
  // One pass over the record feeds all three files.
  RecordReader reader(result);
  std::vector<PathRecord> block;
  std::vector<double> step_channel;
  std::vector<std::span<const double>> columns;
  std::string text;
  while (reader.next(block)) {
    const std::size_t b0 = reader.first_row(), m = block[0].truth_n.size();
    columns.clear();
    for (const PathRecord& r : block) {
      for (int g = 0; g < 2; ++g) columns.emplace_back(r.gauge[g].value);
      columns.emplace_back(r.value_kg);
    }
    if (!result.steps.empty()) {
      step_channel.assign(m, 0.0);
      for (std::size_t s = 0; s < step_rows.size(); ++s)
        for (std::size_t i = std::max(step_rows[s].first, b0); i < std::min(step_rows[s].second, b0 + m); ++i)
          step_channel[i - b0] = result.steps[s].index;
      columns.emplace_back(step_channel);
    }
    lvm.append(columns);
    csv.append(columns);
    // printf's "%.6f" and ",%.9e" through std::to_chars (the same characters).
    text.clear();
    for (std::size_t i = 0; i < m; ++i) {
      char num[64];
      text.append(num, std::to_chars(num, num + sizeof num, (b0 + i) / spec.sample_rate, std::chars_format::fixed, 6).ptr);
      for (const PathRecord& r : block) {
        for (double v : {r.truth_n[i], r.truth_n[i] / common::kGravity}) {
          text += ',';
          text.append(num, std::to_chars(num, num + sizeof num, v, std::chars_format::scientific, 9).ptr);
        }
      }
      text += '\n';
    }
    if (std::fwrite(text.data(), 1, text.size(), f) != text.size()) throw std::runtime_error("cannot write " + dir + "/truth.csv" + " (" + std::strerror(errno) + ")");
  }
  lvm.close();
  csv.close();
  if (std::fclose(truth_file.release()) != 0) throw std::runtime_error("cannot write " + dir + "/truth.csv" + " (" + std::strerror(errno) + ")");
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
