// Constants every part shares, in SI units.
#pragma once

namespace common {

// m/s^2: the DEM's gravity (the value of the paper's LIGGGHTS inputs) and the
// factor that turns a gauge's newtons into kilograms of mass-force, so that a
// grain at rest weighs on the gauges exactly its mass.
inline constexpr double kGravity = 9.81;

}  // namespace common
