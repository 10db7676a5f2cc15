// Checkpoint files: a common::StateArchive as HDF5. Each entry is a dataset under
// /state (doubles as float64, so h5py reads the grain positions directly;
// other types as int32/int64/bytes with `type` and `element_size` attributes),
// with the entry list in /state/manifest and free-form text attributes on the
// root (what wrote it, for which experiment). The file is written beside the
// target and renamed over it, so a kill at any moment leaves either the old
// checkpoint or the new one, never a torn file.
#pragma once
#include <map>
#include <string>

#include "common/state_archive.hpp"

namespace formats {

void write_checkpoint(const std::string& path, const common::StateArchive& state,
                      const std::map<std::string, std::string>& attributes);
// Throws std::runtime_error naming the file on anything unreadable.
common::StateArchive read_checkpoint(const std::string& path, std::map<std::string, std::string>* attributes = nullptr);

}  // namespace formats
