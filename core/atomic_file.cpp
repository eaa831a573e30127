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

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = temporary_path_for(path);
  try {
    {
      errno = 0;
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      // the OS's reason (no such directory, permission denied, no space left on device)
      auto reason = [] { return std::string(errno != 0 ? std::strerror(errno) : "unknown reason"); };
      if (!out) throw std::runtime_error("cannot open '" + tmp + "' for writing: " + reason());
      write(out);
      out.flush();
      if (!out) throw std::runtime_error("error while writing '" + tmp + "': " + reason());
    }
    rename_into_place(tmp, path);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

}  // namespace st::core
