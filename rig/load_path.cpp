#include "rig/load_path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rig {

LoadPathRecorder::LoadPathRecorder(LoadPathSpec spec, double rate, const sensors::FilterSpec& filter)
    : spec_(std::move(spec)), rate_(rate), oversampling_(filter.oversampling), mount_(spec_.mount),
      sub_period_(1.0 / (rate * filter.oversampling)) {
  if (!(rate > 0.0) || filter.oversampling < 1) throw std::invalid_argument("load path: bad sample rate");
  aa_ = sensors::anti_aliasing(filter, rate);
}

// One more oversampled mount reading; at the end of a sample period, that
// period's means and its filtered value (the same sum, in the same order, as
// sensors::anti_alias() over the whole record).
void LoadPathRecorder::complete_sub_period(double mount) {
  if (history_base_ == 0 && history_.empty()) first_sub_ = mount;
  history_.push_back(mount);
  mount_sum_ += mount;
  if (++subs_in_sample_ < oversampling_) return;
  const long m = static_cast<long>(record_->rows());
  double row[kColumns];
  row[kTruth] = truth_sum_ * rate_;
  row[kMount] = mount_sum_ / oversampling_;
  // Inputs before the record count as its first; the history keeps what the
  // filter still reaches.
  row[kFiltered] = aa_.output(m, [&](long i) { return i < history_base_ ? first_sub_ : history_[i - history_base_]; });
  record_->append(row);
  truth_sum_ = 0.0;
  mount_sum_ = 0.0;
  subs_in_sample_ = 0;
  // Forget what the next output no longer reaches (in chunks: amortised O(1)).
  const long taps = static_cast<long>(aa_.taps.size());
  const long oldest_needed = (m + 1) * oversampling_ - aa_.delay - taps + 1;
  const long drop = oldest_needed - history_base_;
  if (drop > 4 * taps) {
    history_.erase(history_.begin(), history_.begin() + drop);
    history_base_ += drop;
  }
}

// Split [t, t + dt) over sub-period boundaries; within the piece the load is
// constant and the mount reading is taken as the mean of its ends.
void LoadPathRecorder::accumulate(double load, double mount_mean, double dt) {
  double left = dt;
  while (left > 0.0) {
    const double piece = std::min(left, sub_period_ - sub_filled_);
    sub_sum_ += mount_mean * piece;
    truth_sum_ += load * piece;
    sub_filled_ += piece;
    left -= piece;
    if (sub_filled_ >= sub_period_ * (1.0 - 1e-9)) {
      const double mean = sub_sum_ / sub_filled_;
      sub_sum_ = 0.0;
      sub_filled_ = 0.0;
      complete_sub_period(mean);
    }
  }
}

void LoadPathRecorder::end_record(double max_gap) {
  const double missing = sub_period_ - sub_filled_;
  if (sub_filled_ > 0.0 && missing > 0.0 && missing <= std::max(max_gap, 1e-3 * sub_period_)) add_dem_step(last_force_z_, missing);
}

void LoadPathRecorder::add_dem_step(double force_z, double dt) {
  last_force_z_ = force_z;
  const double load = spec_.sign * force_z;
  const double before = mount_.reading();
  const double after = mount_.advance(load, dt);
  accumulate(load, 0.5 * (before + after), dt);
  time_ += dt;
}

void LoadPathRecorder::add_constant(double force_z, double duration) {
  // Sub-period by sub-period, so that the ring-down is resolved.
  double left = duration;
  while (left > 0.0) {
    const double piece = std::min(left, sub_period_ - sub_filled_);
    add_dem_step(force_z, piece);
    left -= piece;
  }
}

void LoadPathRecorder::reserve(std::size_t samples) { record_->reserve(samples); }

std::vector<double> LoadPathRecorder::column(int c) const {
  std::vector<double> rows(record_->rows() * kColumns), out(record_->rows());
  record_->read(0, record_->rows(), rows.data());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = rows[i * kColumns + c];
  return out;
}

void LoadPathRecorder::save(common::StateArchive& a, const std::string& pre) const {
  record_->save(a, pre);
  a.put(pre + "mount_history", history_);
  a.put_value(pre + "mount_history_base", static_cast<std::int64_t>(history_base_));
  a.put(pre + "mount_state", mount_.state());
  a.put(pre + "clock", std::vector<double>{time_, sub_filled_, sub_sum_, truth_sum_, mount_sum_, first_sub_});
  a.put_value(pre + "subs_in_sample", static_cast<std::int32_t>(subs_in_sample_));
}

void LoadPathRecorder::load(const common::StateArchive& a, const std::string& pre) {
  if (a.has(pre + "record_width")) {
    record_->load(a, pre);
  } else {
    // A checkpoint of an earlier build, with the record as three arrays.
    std::vector<double> truth, mount, filtered;
    a.get(pre + "truth", truth);
    a.get(pre + "mount_mean", mount);
    a.get(pre + "mount_filtered", filtered);
    if (mount.size() != truth.size() || filtered.size() != truth.size())
      throw std::runtime_error("checkpoint: load-path record has the wrong shape");
    std::vector<double> rows(truth.size() * kColumns);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      rows[i * kColumns + kTruth] = truth[i];
      rows[i * kColumns + kMount] = mount[i];
      rows[i * kColumns + kFiltered] = filtered[i];
    }
    record_->replace(std::move(rows));
  }
  a.get(pre + "mount_history", history_);
  history_base_ = static_cast<long>(a.get_value<std::int64_t>(pre + "mount_history_base"));
  std::vector<double> m, c;
  a.get(pre + "mount_state", m);
  mount_.set_state(m);
  a.get(pre + "clock", c);
  if (c.size() != 6) throw std::runtime_error("checkpoint: load-path clock has the wrong shape");
  time_ = c[0]; sub_filled_ = c[1]; sub_sum_ = c[2]; truth_sum_ = c[3]; mount_sum_ = c[4]; first_sub_ = c[5];
  subs_in_sample_ = a.get_value<std::int32_t>(pre + "subs_in_sample");
}

}  // namespace rig
