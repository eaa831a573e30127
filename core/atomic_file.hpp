#pragma once
/// Output files are written to a temporary file beside the target and renamed into place, so a crash
/// or an error never leaves a half-written result.
#include <functional>
#include <ostream>
#include <string>

namespace st::core {

/// Writes `path` atomically: `write` fills a stream on a temporary file, which is renamed on success
/// and removed on any exception (which is rethrown). Creates missing parent directories.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// A temporary path beside `path` for writers that need a file name (HDF5); commit with rename_into_place.
std::string temporary_path_for(const std::string& path);
/// Removes temporaries of `path` (".NAME.tmp.PID", ".NAME.tmp.PID.*") left by processes that no longer run
/// (a killed run); those of running processes are kept.
void remove_stale_temporaries(const std::string& path);
/// Renames `tmp` to `path` (throws std::runtime_error naming both on failure).
void rename_into_place(const std::string& tmp, const std::string& path);

}  // namespace st::core
