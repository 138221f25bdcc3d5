#pragma once
// How a run shared by several processes is cut (Distributed.cpp explains the scheme).
#include "bdem/base/Communicator.h"
#include "bdem/core/Simulation.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bdem::core {

struct Simulation::Distribution {
    Communicator& comm;
    int rank = 0, size = 1;
    std::vector<std::size_t> sphereBegin;  ///< size + 1: process r owns spheres [sphereBegin[r], sphereBegin[r + 1])
    std::vector<std::int32_t> clumpOrder;  ///< the clumps sorted by their first member
    bool clumpsInOrder = true;             ///< clumpOrder is 0, 1, 2, ...
    std::vector<std::size_t> clumpBegin;   ///< size + 1: process r owns clumpOrder[clumpBegin[r] .. clumpBegin[r + 1])
    std::vector<std::uint8_t> sharedClump; ///< per clump: integrated by every process (loaded or large)
    std::vector<std::int32_t> sharedClumps, clumpsToIntegrate;
    std::vector<std::int32_t> loadedClumps; ///< the clumps whose load process 0 evaluates
    std::vector<std::int32_t> owner;        ///< per sphere
    std::vector<std::vector<std::int32_t>> ghostSend, ghostRecv; ///< per process: spheres
    std::vector<std::vector<std::int32_t>> crossSend, crossRecv; ///< per process: pairs
    std::vector<std::vector<std::byte>> sendBuffers, recvBuffers; ///< per process, reused every step
    bool wallsMove = false;
    std::size_t breaksShared = 0; ///< st_.breaks up to here are known to every process
    Distribution(Communicator& c) : comm(c), rank(c.rank()), size(c.size()) {}
    std::size_t begin() const { return sphereBegin[static_cast<std::size_t>(rank)]; }
    std::size_t end() const { return sphereBegin[static_cast<std::size_t>(rank) + 1]; }
    bool owns(std::size_t s) const { return s >= begin() && s < end(); }
};

} // namespace bdem::core
