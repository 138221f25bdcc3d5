#pragma once
// MPI for the tools (`mpirun -np N <tool> -parallel`): starting and ending MPI, and the communicator the
// engine uses. Built only where CMake finds MPI (BDEM_HAVE_MPI).

#include "bdem/base/Communicator.h"

#include <memory>

namespace bdem::parallel {

/// True when this process was started by mpirun (or another MPI launcher) as one of several or one of one.
bool launchedByMpirun();

/// MPI from construction to destruction. The communicator over all processes is installed as the
/// process's parallelCommunicator() and removed again on destruction.
class MpiSession {
public:
    MpiSession(int& argc, char**& argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;
    int rank() const;
    int size() const;
    /// End every process of the run at once (after an error that not all of them saw).
    [[noreturn]] static void abortAll(int code);

private:
    std::shared_ptr<Communicator> world_;
};

} // namespace bdem::parallel
