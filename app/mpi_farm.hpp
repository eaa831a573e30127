#pragma once
/// The MPI farm of `mpirun -np N sintertwin matrices FLOWSHEET`: the coupling's ReplicateFarm over
/// MPI_COMM_WORLD (OpenMPI, Debian's libopenmpi-dev). MPI is started only when the process was launched by
/// an MPI launcher (mpirun, srun with PMI/PMIx); a plain `sintertwin` never touches MPI.
#include <memory>

#include "coupling/dem_source.hpp"

namespace st::app {

/// The farm when launched by mpirun / srun (MPI_Init done), else null.
std::shared_ptr<coupling::ReplicateFarm> start_mpi_farm(int* argc, char*** argv);
/// MPI_Finalize when started.
void finish_mpi_farm();
/// Stops every rank of the job with `code` (MPI_Abort) when more than one runs; returns otherwise.
void abort_mpi_farm(int code);

}  // namespace st::app
