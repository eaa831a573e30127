#include "app/mpi_farm.hpp"

// the C API only (OpenMPI would otherwise pull in its deprecated C++ bindings)
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace st::app {

namespace {
bool g_started = false;

void check(int rc, const char* call) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw std::runtime_error(std::string(call) + " failed: " + std::string(text, static_cast<std::size_t>(len)));
}

class MpiFarm final : public coupling::ReplicateFarm {
 public:
  MpiFarm() {
    check(MPI_Comm_rank(MPI_COMM_WORLD, &m_rank), "MPI_Comm_rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &m_size), "MPI_Comm_size");
  }
  int rank() const override { return m_rank; }
  int size() const override { return m_size; }
  std::vector<std::string> all_gather(const std::string& mine) override {
    if (mine.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error("the farm's exchange: a record over 2 GB (fewer particles per replicate)");
    const int n = static_cast<int>(mine.size());
    std::vector<int> sizes(static_cast<std::size_t>(m_size)), offsets(static_cast<std::size_t>(m_size), 0);
    check(MPI_Allgather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
    long total = 0;
    for (int k = 0; k < m_size; ++k) {
      offsets[static_cast<std::size_t>(k)] = static_cast<int>(total);
      total += sizes[static_cast<std::size_t>(k)];
    }
    if (total > std::numeric_limits<int>::max()) throw std::runtime_error("the farm's exchange: records over 2 GB in all");
    std::string all(static_cast<std::size_t>(total), '\0');
    check(MPI_Allgatherv(mine.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, MPI_COMM_WORLD), "MPI_Allgatherv");
    std::vector<std::string> out;
    for (int k = 0; k < m_size; ++k)
      out.push_back(all.substr(static_cast<std::size_t>(offsets[static_cast<std::size_t>(k)]), static_cast<std::size_t>(sizes[static_cast<std::size_t>(k)])));
    return out;
  }

 private:
  int m_rank = 0, m_size = 1;
};

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}
}  // namespace

std::shared_ptr<coupling::ReplicateFarm> start_mpi_farm(int* argc, char*** argv) {
  if (!launched_by_mpi()) return nullptr;
  check(MPI_Init(argc, argv), "MPI_Init");
  g_started = true;
  // errors come back as return codes (checked), not as the default abort
  check(MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
  return std::make_shared<MpiFarm>();
}

void finish_mpi_farm() {
  if (g_started) MPI_Finalize();
  g_started = false;
}

void abort_mpi_farm(int code) {
  if (!g_started) return;
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size > 1) MPI_Abort(MPI_COMM_WORLD, code);
}

}  // namespace st::app
