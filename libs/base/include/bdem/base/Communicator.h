#pragma once
// What the engine needs from a group of processes that run one simulation together (MPI, in
// libs/parallel). The engine only talks to this interface, so it builds and runs without MPI; a
// process that is not part of such a group sees no communicator at all (parallelCommunicator() is null).
//
// Every call is collective over the group unless it says otherwise, and every process must make the
// same calls in the same order.

#include <cstddef>
#include <memory>
#include <vector>

namespace bdem {

class Communicator {
public:
    virtual ~Communicator() = default;
    virtual int rank() const = 0;
    virtual int size() const = 0;
    /// The root's bytes to every process; receivers' `data` is resized to the root's length.
    virtual void broadcast(std::vector<std::byte>& data, int root) = 0;
    /// `bytes` at `data` from the root to every process (the length is known to all).
    virtual void broadcastFixed(void* data, std::size_t bytes, int root) = 0;
    /// In place: process r holds the block [offset[r], offset[r] + bytes[r]) of `buffer`; afterwards
    /// every process holds every block (on the root only, for gatherBlocks).
    virtual void allGatherBlocks(void* buffer, const std::vector<std::size_t>& offset, const std::vector<std::size_t>& bytes) = 0;
    virtual void gatherBlocks(void* buffer, const std::vector<std::size_t>& offset, const std::vector<std::size_t>& bytes, int root) = 0;
    /// `bytes` from every process into `all` (size() * bytes), in rank order.
    virtual void allGatherFixed(const void* mine, std::size_t bytes, void* all) = 0;
    /// Point to point with the sizes known on both sides: send[r] goes to process r and recv[r] (sized
    /// by the caller) comes from it. Empty messages are not sent.
    virtual void exchange(const std::vector<std::vector<std::byte>>& send, std::vector<std::vector<std::byte>>& recv) = 0;
};

/// The group this process simulates with, or null when it runs alone (no -parallel).
Communicator* parallelCommunicator();
/// The same, shared: to set it aside for a while and put it back.
std::shared_ptr<Communicator> sharedParallelCommunicator();
void setParallelCommunicator(std::shared_ptr<Communicator> communicator);

} // namespace bdem
