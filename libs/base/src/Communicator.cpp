#include "bdem/base/Communicator.h"

namespace bdem {

namespace {
std::shared_ptr<Communicator>& processCommunicator() {
    static std::shared_ptr<Communicator> communicator;
    return communicator;
}
} // namespace

Communicator* parallelCommunicator() { return processCommunicator().get(); }
std::shared_ptr<Communicator> sharedParallelCommunicator() { return processCommunicator(); }
void setParallelCommunicator(std::shared_ptr<Communicator> communicator) { processCommunicator() = std::move(communicator); }

} // namespace bdem
