// The merged outputs of a sweep, made from the finished jobs' steps.csv:
//   DIR/points.csv     each point's axis values
//   DIR/summary.csv    per point and step: realizations, then mean, sd and
//                      standard error of h/d, the gauges' wall and base force
//                      / M g and the DEM's (dem_wall_norm, dem_base_norm)
//   DIR/campaign.h5    the sweep (file text, axes, points) and every finished
//                      job's steps, and the summary, for h5py:
//                        /sweep              attributes file, experiment, combine, realizations, seed; text
//                        /axes/<i>           attribute key; values (strings); cases: overrides per value
//                        /points/pNN         attributes <axis key> = value
//                        /points/pNN/rK      attribute seed; one dataset per steps.csv column
//                        /summary            one dataset per summary.csv column (point values as strings)
//   DIR/figures/       one PNG per axis: normalised wall force against h/d,
//                      a curve per value with standard-error bars
//                      (scripts/plot_sweep.py, matplotlib)
// Each file is written whole beside its final name and then renamed, so a
// reader never sees half of one.
#pragma once
#include <string>

#include "protocols/sweep.hpp"

namespace rig_app {

void write_points_csv(const protocols::Sweep& w, const std::string& out_dir);
// summary.csv and campaign.h5, and the figures if `figures`; returns how many
// jobs have finished.
int write_campaign_outputs(const protocols::Sweep& w, const std::string& out_dir, bool figures = true);

}  // namespace rig_app
