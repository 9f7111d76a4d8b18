// The program built without MPI (CMake found none, or -DHFDEM_MPI=OFF): `--mpi` says how
// to get it. case_batch_mpi.cpp is the real one.
#include "scenarios/case_batch_mpi.hpp"

namespace hfdem {

bool mpi_batch_available() {
    return false;
}

MpiBatchOutcome run_case_batch_mpi(const std::vector<BatchCase>&, BatchOptions) {
    throw BatchError("--mpi: this hfdem was built without MPI; install it (Debian: apt-get "
                     "install openmpi-bin libopenmpi-dev), then configure and build again "
                     "(cmake -S . -B build -DHFDEM_MPI=ON && cmake --build build)");
}

} // namespace hfdem
