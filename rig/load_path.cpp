#include "rig/load_path.hpp"

#include <cmath>
#include <stdexcept>

namespace rig {

LoadPathRecorder::LoadPathRecorder(LoadPathSpec spec, double rate, int oversampling)
    : spec_(std::move(spec)), rate_(rate), oversampling_(oversampling), mount_(spec_.mount),
      sub_period_(1.0 / (rate * oversampling)) {
  if (!(rate > 0.0) || oversampling < 1) throw std::invalid_argument("load path: bad sample rate");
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
      mount_os_.push_back(sub_sum_ / sub_filled_);
      sub_sum_ = 0.0;
      sub_filled_ = 0.0;
      if (++subs_in_sample_ == oversampling_) {
        truth_.push_back(truth_sum_ * rate_);
        truth_sum_ = 0.0;
        subs_in_sample_ = 0;
      }
    }
  }
}

void LoadPathRecorder::add_step(double force_z, double dt) {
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
    add_step(force_z, piece);
    left -= piece;
  }
}

void LoadPathRecorder::save(sim::StateArchive& a, const std::string& pre) const {
  a.put(pre + "truth", truth_);
  a.put(pre + "mount_oversampled", mount_os_);
  a.put(pre + "mount_state", mount_.state());
  a.put(pre + "clock", std::vector<double>{time_, sub_filled_, sub_sum_, truth_sum_});
  a.put_value(pre + "subs_in_sample", static_cast<std::int32_t>(subs_in_sample_));
}

void LoadPathRecorder::load(const sim::StateArchive& a, const std::string& pre) {
  a.get(pre + "truth", truth_);
  a.get(pre + "mount_oversampled", mount_os_);
  std::vector<double> m, c;
  a.get(pre + "mount_state", m);
  mount_.set_state(m);
  a.get(pre + "clock", c);
  if (c.size() != 4) throw std::runtime_error("checkpoint: load-path clock has the wrong shape");
  time_ = c[0]; sub_filled_ = c[1]; sub_sum_ = c[2]; truth_sum_ = c[3];
  subs_in_sample_ = a.get_value<std::int32_t>(pre + "subs_in_sample");
}

}  // namespace rig
