// The files and the directory of a `rig run` of an experiment: the refusals
// before it starts (a directory that holds results, too little free space),
// the lock that keeps a second run out, and steps.csv and summary.csv.
#pragma once
#include <string>
#include <vector>

#include "protocols/experiment.hpp"
#include "protocols/step_filling.hpp"

namespace rig_app {

// Refuses (common::InputError) an output directory that exists and is not empty,
// unless `force`; and one that is a file.
void check_output_directory(const std::string& out_dir, bool force);

// Bytes the acquisition files of a run will take (LVM, catman CSV, truth CSV,
// HDF5: about 300 bytes per 2000 Hz sample row, measured), and a refusal
// (common::InputError) when the file system has less than that free.
double estimated_output_bytes(const protocols::Experiment& e);
void check_free_space(const std::string& out_dir, double bytes);

// Writes a file beside its target and renames it over it: a kill at any moment
// leaves the old file or the new one, never a torn one.
void write_file_atomically(const std::string& path, const std::string& text);

// One row per realization and step; and per step the mean and standard
// deviation over the realizations (the paper's error bars), over the steps
// every realization with results has completed.
std::string steps_csv(const std::vector<std::vector<protocols::StepResult>>& all);
std::string summary_csv(const std::vector<std::vector<protocols::StepResult>>& all);

// What a run writes at the top of its directory: a forced run replaces all
// of it, so no realization of an earlier, larger run is left for rig compare.
void clear_previous_outputs(const std::string& dir);

// One run writes into a directory at a time: the lock (flock on
// DIR/.rig.lock) lasts as long as the run, and a second run is refused.
class OutputLock {
 public:
  explicit OutputLock(const std::string& dir);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace rig_app
