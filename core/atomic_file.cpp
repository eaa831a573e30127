#include "core/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace st::core {

std::string temporary_path_for(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  std::string name(".");
  name.append(p.filename().string()).append(".tmp.").append(std::to_string(::getpid()));
  return (p.parent_path() / name).string();
}

void remove_stale_temporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::string prefix(".");  // appended, not operator+ (GCC 12's -Wrestrict false positive)
  prefix.append(p.filename().string()).append(".tmp.");
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    std::size_t end = prefix.size();
    while (end < name.size() && std::isdigit(static_cast<unsigned char>(name[end]))) ++end;
    if (end == prefix.size() || (end < name.size() && name[end] != '.')) continue;
    const auto pid = static_cast<pid_t>(std::stol(name.substr(prefix.size(), end - prefix.size())));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // ours, or a live process's
    fs::remove(e.path(), ec);
  }
}

void rename_into_place(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
  }
}

namespace {
/// Writes a temporary beside `path` and returns its name; removes it and rethrows on any failure.
std::string write_temporary(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = temporary_path_for(path);
  try {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    // the OS's reason (no such directory, permission denied, no space left on device)
    auto reason = [] { return std::string(errno != 0 ? std::strerror(errno) : "unknown reason"); };
    if (!out) throw std::runtime_error("cannot open '" + tmp + "' for writing: " + reason());
    write(out);
    out.flush();
    if (!out) throw std::runtime_error("error while writing '" + tmp + "': " + reason());
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  return tmp;
}
}  // namespace

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  rename_into_place(write_temporary(path, write), path);
}

void write_files_atomically(const std::vector<std::pair<std::string, std::function<void(std::ostream&)>>>& files) {
  std::vector<std::string> tmps;
  try {
    for (const auto& [path, write] : files) tmps.push_back(write_temporary(path, write));
  } catch (...) {
    std::error_code ec;
    for (const auto& t : tmps) std::filesystem::remove(t, ec);
    throw;
  }
  for (std::size_t k = 0; k < files.size(); ++k) rename_into_place(tmps[k], files[k].first);
}

StagedOutput::StagedOutput(std::string out_dir) : m_out(std::move(out_dir)) {
  namespace fs = std::filesystem;
  const fs::path out = fs::absolute(m_out).lexically_normal();
  const fs::path leaf = out.has_filename() ? out.filename() : out.parent_path().filename();
  std::string name(".");  // appended, not operator+ (GCC 12's -Wrestrict false positive)
  name.append(leaf.string()).append(".staging.").append(std::to_string(::getpid()));
  m_stage = ((out.has_filename() ? out.parent_path() : out.parent_path().parent_path()) / name).string();
  std::error_code ec;
  fs::remove_all(m_stage, ec);
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  std::filesystem::remove_all(m_stage, ec);
}

std::string StagedOutput::path(const std::string& name) {
  m_names.push_back(name);
  return (std::filesystem::path(m_stage) / name).string();
}

void StagedOutput::commit() {
  namespace fs = std::filesystem;
  fs::create_directories(m_out);
  for (const std::string& n : m_names) {
    const fs::path from = fs::path(m_stage) / n;
    if (!fs::exists(from)) continue;  // a writer that chose not to write
    fs::create_directories((fs::path(m_out) / n).parent_path());
    rename_into_place(from.string(), (fs::path(m_out) / n).string());
  }
  m_names.clear();
}

}  // namespace st::core
