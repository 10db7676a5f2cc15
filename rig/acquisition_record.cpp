#include "rig/acquisition_record.hpp"

#include <algorithm>
#include <cmath>

#include "rig/load_path.hpp"
#include "sensors/signal.hpp"

namespace rig {

std::size_t AcquisitionResult::sample_of(double dem_time) const {
  return static_cast<std::size_t>(std::llround((pre_record + dem_time) * sample_rate));
}

namespace {
// Each gauge's share of its path's load (a symmetric mount: equal shares).
double gauge_share(const PathChannels& pc) { return 1.0 / static_cast<double>(pc.gauges.size()); }
}  // namespace

RecordReader::RecordReader(const AcquisitionResult& r, std::size_t block_rows)
    : result_(r), block_(std::max<std::size_t>(1, block_rows)), rows_(r.rows) {
  for (const PathChannels& pc : r.paths) {
    first_chain_.push_back(chains_.size());
    for (const GaugeChannel& g : pc.gauges) chains_.emplace_back(g.spec, r.sample_rate, pc.anti_aliasing, g.rng);
  }
  // Taring, as the lab zeroes its channels: the mean of each gauge's first
  // tare_samples values, from a copy of its chain.
  tare_.assign(chains_.size(), 0.0);
  const std::size_t nt = std::min(r.tare_samples, rows_);
  if (nt == 0) return;
  std::vector<double> share(nt), value(nt);
  std::vector<std::int32_t> code(nt);
  for (std::size_t q = 0; q < r.paths.size(); ++q) {
    raw_.resize(nt * LoadPathRecorder::kColumns);
    r.paths[q].record->read(0, nt, raw_.data());
    const double each = gauge_share(r.paths[q]);
    for (std::size_t i = 0; i < nt; ++i) share[i] = each * raw_[i * LoadPathRecorder::kColumns + LoadPathRecorder::kFiltered];
    for (std::size_t g = 0; g < r.paths[q].gauges.size(); ++g) {
      sensors::GaugeChain copy = chains_[first_chain_[q] + g];
      copy.process(share, code, value);
      tare_[first_chain_[q] + g] = sensors::mean(value, 0, nt);
    }
  }
}

bool RecordReader::next(std::vector<PathRecord>& out) {
  if (next_ >= rows_) return false;
  const std::size_t m = std::min(block_, rows_ - next_);
  constexpr int w = LoadPathRecorder::kColumns;
  out.resize(result_.paths.size());
  share_.resize(m);
  raw_.resize(m * w);
  for (std::size_t q = 0; q < result_.paths.size(); ++q) {
    const PathChannels& pc = result_.paths[q];
    PathRecord& rec = out[q];
    rec.name = pc.name;
    pc.record->read(next_, m, raw_.data());
    rec.truth_n.resize(m);
    rec.mount_n.resize(m);
    const double each = gauge_share(pc);
    for (std::size_t i = 0; i < m; ++i) {
      rec.truth_n[i] = raw_[i * w + LoadPathRecorder::kTruth];
      rec.mount_n[i] = raw_[i * w + LoadPathRecorder::kMount];
      // Symmetric mount: each gauge carries its share of the load and is calibrated for it.
      share_[i] = each * raw_[i * w + LoadPathRecorder::kFiltered];
    }
    rec.gauges.resize(pc.gauges.size());
    for (std::size_t g = 0; g < pc.gauges.size(); ++g) {
      sensors::GaugeChain& chain = chains_[first_chain_[q] + g];
      sensors::GaugeRecord& gr = rec.gauges[g];
      gr.code.resize(m);
      gr.value.resize(m);
      const std::size_t clipped_before = chain.clipped();
      chain.process(share_, gr.code, gr.value);
      gr.clipped = chain.clipped() - clipped_before;
      gr.tare = tare_[first_chain_[q] + g];
      for (double& v : gr.value) v -= gr.tare;
    }
    // The first gauge's values, then the others added (gauge 1 + gauge 2 + ...).
    if (rec.gauges.empty()) rec.value_kg.assign(m, 0.0);
    else rec.value_kg.assign(rec.gauges[0].value.begin(), rec.gauges[0].value.end());
    for (std::size_t g = 1; g < rec.gauges.size(); ++g)
      for (std::size_t i = 0; i < m; ++i) rec.value_kg[i] += rec.gauges[g].value[i];
  }
  first_ = next_;
  next_ += m;
  return true;
}

}  // namespace rig
