#include "protocols/quiet_detector.hpp"

#include <algorithm>

#include "rig/load_path.hpp"

namespace protocols {

QuietDetector::QuietDetector(const ShortcutSpec& spec, const sim::DemSystem& sys) : spec_(spec) {
  for (std::size_t w = 0; w < sys.walls().size(); ++w) {
    if (sys.walls()[w].name == rig::kTubeWall) wall_[0] = static_cast<int>(w);
    if (sys.walls()[w].name == rig::kBaseWall) wall_[1] = static_cast<int>(w);
  }
}

bool QuietDetector::sample(const sim::DemSystem& sys, double weight) {
  QuietState& s = state;
  if (s.found || sys.time() < s.next_sample) return false;
  s.next_sample = sys.time() + 1e-3;
  const auto& q = sys.particles();
  double v2 = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) v2 = std::max(v2, q.vx[i] * q.vx[i] + q.vy[i] * q.vy[i] + q.vz[i] * q.vz[i]);
  double f[2];
  for (int a = 0; a < 2; ++a) f[a] = wall_[a] >= 0 ? sys.walls()[wall_[a]].tally.force.z : 0.0;
  bool ok = v2 < spec_.quiet_speed * spec_.quiet_speed && sys.diagnostics().ballistic == 0;
  if (ok && s.quiet_since >= 0.0)
    for (int a = 0; a < 2; ++a) {
      s.f_lo[a] = std::min(s.f_lo[a], f[a]);
      s.f_hi[a] = std::max(s.f_hi[a], f[a]);
      ok = ok && s.f_hi[a] - s.f_lo[a] <= spec_.quiet_force_change * weight;
    }
  if (!ok || s.quiet_since < 0.0) {
    s.quiet_since = ok ? sys.time() : -1.0;
    for (int a = 0; a < 2; ++a) s.f_lo[a] = s.f_hi[a] = f[a];
    return false;
  }
  if (sys.time() - s.quiet_since < spec_.quiet_confirmation) return false;
  s.found = true;
  for (int a = 0; a < 2; ++a) s.frozen[a] = f[a];
  return true;
}

}  // namespace protocols
