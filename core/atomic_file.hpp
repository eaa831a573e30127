#pragma once
/// Output files are written to a temporary file beside the target and renamed into place, so a crash
/// or an error never leaves a half-written result.
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace st::core {

/// Writes `path` atomically: `write` fills a stream on a temporary file, which is renamed on success
/// and removed on any exception (which is rethrown). Creates missing parent directories.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Writes several files as one: every file goes to its temporary first, and only when all are written are
/// they renamed into place; a failure writing any of them leaves none behind.
void write_files_atomically(const std::vector<std::pair<std::string, std::function<void(std::ostream&)>>>& files);

/// A command's output files written as one: each goes to a staging directory beside `out_dir`, and commit()
/// moves them all into `out_dir`; a command that fails before (the destructor runs without a commit) leaves
/// none of them behind.
class StagedOutput {
 public:
  explicit StagedOutput(std::string out_dir);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;
  /// Where to write the output file `name` (relative to the output directory).
  std::string path(const std::string& name);
  /// Moves every staged file into the output directory (created if missing).
  void commit();

 private:
  std::string m_out, m_stage;
  std::vector<std::string> m_names;
};

/// A temporary path beside `path` for writers that need a file name (HDF5); commit with rename_into_place.
std::string temporary_path_for(const std::string& path);
/// Removes temporaries of `path` (".NAME.tmp.PID", ".NAME.tmp.PID.*") left by processes that no longer run
/// (a killed run); those of running processes are kept.
void remove_stale_temporaries(const std::string& path);
/// Renames `tmp` to `path` (throws std::runtime_error naming both on failure).
void rename_into_place(const std::string& tmp, const std::string& path);

}  // namespace st::core
