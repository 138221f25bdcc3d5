// A run shared by several processes (mpirun -np N <tool> -parallel), with the answers of the serial run
// to the bit. Process 0 runs the tool; at each step() call it sends the whole state to the others
// (serveParallelSteps), all of them step it together, and the state comes back to process 0 at the end.
//
// How the work is shared: the spheres are cut into one contiguous block of rows per process, by the same
// work estimate as the threads' blocks (a rigid particle is never cut; the sleeper and any body with a
// load is integrated by every process alike). A process computes the pair forces of its rows and the
// gather and integration of its spheres. So it needs, each step, the motion of the spheres its rows meet
// in other blocks (ghosts), and the forces of the pairs that other blocks' rows hold with its spheres:
// both lists follow from the neighbour tables, which every process holds whole and builds alike. Every
// number is computed by the same operations in the same order as in the serial run, only elsewhere, so
// nothing depends on the number of processes. The blocks are shared in full only at a neighbour rebuild,
// at the energy guard's checks and at the end of the call.
#include "Distribution.h"
#include "bdem/base/Communicator.h"
#include "bdem/base/Error.h"
#include "bdem/core/Simulation.h"
#include "bdem/core/State.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <string>
#include <memory>
#include <type_traits>

namespace bdem::core {

ParallelTraffic& parallelTraffic() {
    static ParallelTraffic traffic;
    return traffic;
}

namespace {

/// Adds the seconds from construction to destruction to a counter.
class Timed {
public:
    explicit Timed(double& seconds) : seconds_(seconds), start_(std::chrono::steady_clock::now()) {}
    ~Timed() { seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
    Timed(const Timed&) = delete;
    Timed& operator=(const Timed&) = delete;

private:
    double& seconds_;
    std::chrono::steady_clock::time_point start_;
};

std::size_t totalBytes(const std::vector<std::vector<std::byte>>& messages) {
    std::size_t total = 0;
    for (const auto& m : messages) total += m.size();
    return total;
}

// A clump with more members than this is integrated by every process: the sleeper would otherwise tie
// a whole block to one process, and its force is one sum over members that several blocks hold.
constexpr int kSharedClumpMembers = 64;

// What goes as its bytes: plain values, and records of them (Eigen's fixed-size vectors hold their
// numbers inline, though they do not declare themselves trivially copyable).
template <class T>
constexpr bool kBitwise = std::is_trivially_copyable_v<T> || std::is_standard_layout_v<T>;

/// Writes values as bytes, or (a digest) only mixes them into two 64-bit hashes.
class Writer {
public:
    explicit Writer(bool digestOnly = false) : digestOnly_(digestOnly) {}
    std::vector<std::byte> bytes;
    void raw(const void* data, std::size_t size) {
        if (size == 0) return;
        const auto* p = static_cast<const std::byte*>(data);
        if (!digestOnly_) {
            bytes.insert(bytes.end(), p, p + size);
            return;
        }
        std::size_t k = 0;
        for (; k + 8 <= size; k += 8) mix(p + k, 8);
        if (k < size) mix(p + k, size - k);
        a_ ^= size;
    }
    std::pair<std::uint64_t, std::uint64_t> digest() const { return {a_, b_}; }
    template <class T>
    void value(const T& v) {
        if constexpr (std::is_same_v<T, std::string>) {
            value(static_cast<std::uint64_t>(v.size()));
            raw(v.data(), v.size());
        } else {
            static_assert(kBitwise<T>);
            raw(&v, sizeof v);
        }
    }
    template <class T>
    void vector(const std::vector<T>& v) {
        value(static_cast<std::uint64_t>(v.size()));
        if constexpr (std::is_same_v<T, std::string>) {
            for (const T& item : v) value(item);
        } else {
            static_assert(kBitwise<T>);
            raw(v.data(), v.size() * sizeof(T));
        }
    }

private:
    void mix(const std::byte* p, std::size_t n) {
        std::uint64_t word = 0;
        std::memcpy(&word, p, n);
        a_ = (a_ ^ word) * 0x9E3779B97F4A7C15ull;
        a_ ^= a_ >> 29;
        b_ = (b_ + word) * 0xC2B2AE3D27D4EB4Full;
        b_ = (b_ << 31) | (b_ >> 33);
    }
    bool digestOnly_;
    std::uint64_t a_ = 0x243F6A8885A308D3ull, b_ = 0x13198A2E03707344ull;
};

class Reader {
public:
    explicit Reader(const std::vector<std::byte>& b) : bytes_(b) {}
    void raw(void* data, std::size_t size) {
        if (size == 0) return; // an empty vector's data() may be null, which memcpy must not see
        if (at_ + size > bytes_.size()) throw std::logic_error("parallel: a replica ended early");
        std::memcpy(data, bytes_.data() + at_, size);
        at_ += size;
    }
    template <class T>
    void value(T& v) {
        if constexpr (std::is_same_v<T, std::string>) {
            std::uint64_t n = 0;
            value(n);
            v.resize(n);
            raw(v.data(), n);
        } else {
            raw(&v, sizeof v);
        }
    }
    template <class T>
    void vector(std::vector<T>& v) {
        std::uint64_t n = 0;
        value(n);
        v.resize(n);
        if constexpr (std::is_same_v<T, std::string>) {
            for (T& item : v) value(item);
        } else {
            raw(v.data(), n * sizeof(T));
        }
    }

private:
    const std::vector<std::byte>& bytes_;
    std::size_t at_ = 0;
};

struct PackColumns {
    Writer& out;
    template <class T>
    void operator()(Column<T> c) const { out.vector(c.values); }
    template <class Row, class T>
    void operator()(const Field<Row, T>& f) const {
        out.value(static_cast<std::uint64_t>(f.rows.size()));
        for (Row& row : f.rows) out.value(f.at(row));
    }
    template <class T>
    void operator()(const Value<T>& v) const { out.value(v.value); }
};

struct UnpackColumns {
    Reader& in;
    template <class T>
    void operator()(Column<T> c) const { in.vector(c.values); }
    template <class Row, class T>
    void operator()(const Field<Row, T>& f) const {
        std::uint64_t n = 0;
        in.value(n);
        f.rows.resize(n);
        for (Row& row : f.rows) in.value(f.at(row));
    }
    template <class T>
    void operator()(const Value<T>& v) const { in.value(v.value); }
};

/// Byte blocks [first[r], first[r + 1]) of items of `itemBytes` each.
void blocksOf(const std::vector<std::size_t>& first, std::size_t itemBytes, std::vector<std::size_t>& offset,
              std::vector<std::size_t>& bytes) {
    const std::size_t size = first.size() - 1;
    offset.resize(size);
    bytes.resize(size);
    for (std::size_t r = 0; r < size; ++r) {
        offset[r] = first[r] * itemBytes;
        bytes[r] = (first[r + 1] - first[r]) * itemBytes;
    }
}

/// Process r's items [first[r], first[r + 1]) of `column` to every process (or to process 0).
template <class T>
void shareItems(Communicator& comm, std::vector<T>& column, const std::vector<std::size_t>& first, bool rootOnly) {
    std::vector<std::size_t> offset, bytes;
    blocksOf(first, sizeof(T), offset, bytes);
    if (rootOnly) comm.gatherBlocks(column.data(), offset, bytes, 0);
    else comm.allGatherBlocks(column.data(), offset, bytes);
}

/// The same for a whole column, whose blocks cover it; an optional column that is off (empty) is left.
template <class T>
void shareColumn(Communicator& comm, std::vector<T>& column, const std::vector<std::size_t>& first, bool rootOnly) {
    if (column.size() == first.back()) shareItems(comm, column, first, rootOnly);
}

template <class T>
void put(std::vector<std::byte>& out, const T& value) {
    const auto* p = reinterpret_cast<const std::byte*>(&value);
    out.insert(out.end(), p, p + sizeof(T));
}

} // namespace

bool Simulation::leadsParallelRun() const {
    const Communicator* comm = parallelCommunicator();
    return comm && comm->size() > 1 && comm->rank() == 0 && !dist_;
}

namespace {

// The first byte of process 0's message at a step() call: the whole state follows, or only the count
// of steps, when the state is the one the processes hold from the end of the last call.
constexpr char kReplica = 'R', kContinue = 'C';

/// What process 0 keeps of its last shared call: which simulation, and the digest of its state at the end.
struct LastSharedCall {
    const void* simulation = nullptr;
    std::pair<std::uint64_t, std::uint64_t> digest{};
    bool valid = false;
};
LastSharedCall lastSharedCall;

} // namespace

std::vector<std::byte> Simulation::packReplica(std::int64_t count) {
    Writer out;
    out.value(kReplica);
    out.value(count);
    writeReplica(out);
    return std::move(out.bytes);
}

std::pair<std::uint64_t, std::uint64_t> Simulation::replicaDigest() {
    Writer out(true);
    writeReplica(out);
    return out.digest();
}

template <class Out>
void Simulation::writeReplica(Out& out) {
    out.value(st_.settings.threads);
    out.value(vectorKernel_);
    out.value(avx2Kernel_);
    out.vector(sphereScale_);
    out.vector(clumpScale_);
    std::vector<std::int32_t> loaded;
    for (const auto& [clump, load] : clumpLoads_) loaded.push_back(clump);
    out.vector(loaded);
    forEachColumn(st_, PackColumns{out});
    for (const Wall& wall : st_.walls) out.vector(wall.facets);
}

std::int64_t Simulation::adoptReplica(const std::vector<std::byte>& bytes, std::vector<std::int32_t>& loadedClumps) {
    Reader in(bytes);
    std::int64_t count = 0;
    int threads = 1;
    char tag = 0;
    in.value(tag);
    in.value(count);
    in.value(threads);
    in.value(vectorKernel_);
    in.value(avx2Kernel_);
    in.vector(sphereScale_);
    in.vector(clumpScale_);
    in.vector(loadedClumps);
    forEachColumn(st_, UnpackColumns{in});
    for (Wall& wall : st_.walls) in.vector(wall.facets);
    st_.settings.threads = threads;
    // what loadState derives from a prepared state, with the masses as process 0 steps them (scaled or not)
    deriveBondsAndFreeSpheres();
    rebuildLaws();
    lawsDirty_ = false;
    rowWritten_.assign(st_.radius.size(), 0);
    buildReverseIndex();
    computePeriodicShifts(st_.positionAtBuild);
    ready_ = true;
    return count;
}

void Simulation::leadParallelSteps(std::int64_t count) {
    Communicator& comm = *parallelCommunicator();
    ParallelTraffic& traffic = parallelTraffic();
    ++traffic.calls;
    traffic.steps += count;
    {
        Timed timed(traffic.replicaSeconds);
        // the processes still hold this state from the end of the last call unless the tool changed it
        const bool goOn = lastSharedCall.valid && lastSharedCall.simulation == this && lastSharedCall.digest == replicaDigest();
        lastSharedCall.valid = false;
        std::vector<std::byte> message;
        if (goOn) {
            Writer out;
            out.value(kContinue);
            out.value(count);
            message = std::move(out.bytes);
        } else {
            message = packReplica(count);
        }
        comm.broadcast(message, 0);
        traffic.replicaBytes += static_cast<double>(message.size()) * (comm.size() - 1);
    }
    std::vector<std::int32_t> loaded;
    for (const auto& [clump, load] : clumpLoads_) loaded.push_back(clump);
    Distribution distribution(comm);
    struct Leave {
        Simulation& sim;
        ~Leave() {
            sim.dist_ = nullptr;
            sim.balanceWork(); // the serial blocks again, for anything this process runs on its own
        }
    } leave{*this};
    startDistribution(distribution, loaded);
    advance(count);
    Timed timed(traffic.replicaSeconds);
    shareState(true);
    lastSharedCall = LastSharedCall{this, replicaDigest(), true};
}

void Simulation::serveParallelSteps() {
    Communicator* comm = parallelCommunicator();
    if (!comm) return;
    // kept from one call to the next: when process 0 has not changed its state since, this process's
    // blocks are still current (the others' are refreshed as the steps need them)
    std::unique_ptr<Simulation> sim;
    std::vector<std::int32_t> loaded;
    for (;;) {
        std::vector<std::byte> message;
        comm->broadcast(message, 0);
        if (message.empty()) return; // process 0 is done
        std::int64_t count = 0;
        if (static_cast<char>(message[0]) == kReplica) {
            sim = std::make_unique<Simulation>();
            count = sim->adoptReplica(message, loaded);
        } else {
            if (!sim) throw std::logic_error("parallel: asked to go on with a state this process does not hold");
            std::memcpy(&count, message.data() + 1, sizeof count);
        }
        message = {};
        Distribution distribution(*comm);
        try {
            sim->startDistribution(distribution, loaded);
            sim->advance(count);
            sim->shareState(true);
            sim->dist_ = nullptr;
        } catch (const std::exception&) {
            // every process stopped at the same check; process 0 reports it and sends the state afresh
            sim.reset();
        }
    }
}

void Simulation::endParallelRun() {
    Communicator* comm = parallelCommunicator();
    if (!comm || comm->size() < 2 || comm->rank() != 0) return;
    std::vector<std::byte> none;
    comm->broadcast(none, 0);
}

void Simulation::startDistribution(Distribution& d, const std::vector<std::int32_t>& loadedClumps) {
    dist_ = &d;
    d.loadedClumps = loadedClumps;
    const std::size_t clumps = st_.clumpMass.size();
    d.sharedClump.assign(clumps, 0);
    for (std::int32_t c : loadedClumps) d.sharedClump[static_cast<std::size_t>(c)] = 1;
    for (std::size_t c = 0; c < clumps; ++c) {
        if (st_.clumpEnd[c] - st_.clumpBegin[c] > kSharedClumpMembers) d.sharedClump[c] = 1;
        if (d.sharedClump[c]) d.sharedClumps.push_back(static_cast<std::int32_t>(c));
    }
    d.wallsMove = std::any_of(st_.walls.begin(), st_.walls.end(), [](const Wall& w) { return w.servo || !w.velocity.isZero(0.0); });
    d.breaksShared = st_.breaks.size();
    balanceWork();
}

void Simulation::distributeWork() {
    Distribution& d = *dist_;
    const std::size_t n = st_.radius.size();
    const auto size = static_cast<std::size_t>(d.size);
    if (n < 2 * size)
        throw InputError("-parallel: " + std::to_string(d.size) + " processes for " + std::to_string(n) +
                         " spheres leave some of them without work; use at most " + std::to_string(std::max<std::size_t>(1, n / 2)) +
                         " processes");
    // the work of a sphere in both passes, as the threads' blocks count it
    std::vector<double> prefix(n + 1, 0.0);
    for (std::size_t s = 0; s < n; ++s)
        prefix[s + 1] = prefix[s] + 3.0 + (st_.pairStart[s + 1] - st_.pairStart[s]) +
                        1.5 * (st_.wallStart[s + 1] - st_.wallStart[s]) + 0.5 * (revStart_[s + 1] - revStart_[s]);
    d.sphereBegin.assign(size + 1, n);
    d.sphereBegin[0] = 0;
    for (std::size_t r = 1; r < size; ++r) {
        const double target = prefix[n] * static_cast<double>(r) / static_cast<double>(size);
        std::size_t cut = static_cast<std::size_t>(std::lower_bound(prefix.begin(), prefix.end(), target) - prefix.begin());
        cut = std::clamp(cut, d.sphereBegin[r - 1], n);
        // a rigid particle stays whole in one block
        if (cut < n && st_.clump[cut] >= 0) {
            const auto c = static_cast<std::size_t>(st_.clump[cut]);
            if (!d.sharedClump[c]) cut = std::max(d.sphereBegin[r - 1], static_cast<std::size_t>(st_.clumpBegin[c]));
        }
        d.sphereBegin[r] = cut;
    }
    for (std::size_t r = 0; r < size; ++r)
        if (d.sphereBegin[r + 1] == d.sphereBegin[r])
            throw InputError("-parallel: the work of " + std::to_string(n) + " spheres does not divide into " + std::to_string(d.size) +
                             " blocks (process " + std::to_string(r) + " would have none); use fewer processes");
    d.owner.resize(n);
    for (std::size_t r = 0; r < size; ++r)
        for (std::size_t s = d.sphereBegin[r]; s < d.sphereBegin[r + 1]; ++s) d.owner[s] = static_cast<std::int32_t>(r);
    // a clump belongs to the block of its first member; clumps made later of spheres made earlier (the
    // bed's particles turned rigid after the sleeper) are not in sphere order, so the blocks run over
    // the clumps sorted by their first member
    const std::size_t clumps = st_.clumpMass.size();
    d.clumpOrder.resize(clumps);
    for (std::size_t c = 0; c < clumps; ++c) d.clumpOrder[c] = static_cast<std::int32_t>(c);
    std::stable_sort(d.clumpOrder.begin(), d.clumpOrder.end(),
                     [&](std::int32_t a, std::int32_t b) { return st_.clumpBegin[a] < st_.clumpBegin[b]; });
    d.clumpsInOrder = std::is_sorted(st_.clumpBegin.begin(), st_.clumpBegin.end());
    d.clumpBegin.assign(size + 1, clumps);
    d.clumpBegin[0] = 0;
    for (std::size_t r = 1; r < size; ++r) {
        const auto first = static_cast<std::int32_t>(d.sphereBegin[r]);
        d.clumpBegin[r] = static_cast<std::size_t>(
            std::lower_bound(d.clumpOrder.begin(), d.clumpOrder.end(), first,
                             [&](std::int32_t c, std::int32_t sphere) { return st_.clumpBegin[c] < sphere; }) -
            d.clumpOrder.begin());
    }
    d.clumpsToIntegrate.clear();
    for (std::size_t k = d.clumpBegin[static_cast<std::size_t>(d.rank)]; k < d.clumpBegin[static_cast<std::size_t>(d.rank) + 1]; ++k)
        if (!d.sharedClump[static_cast<std::size_t>(d.clumpOrder[k])]) d.clumpsToIntegrate.push_back(d.clumpOrder[k]);
    d.clumpsToIntegrate.insert(d.clumpsToIntegrate.end(), d.sharedClumps.begin(), d.sharedClumps.end());
    std::sort(d.clumpsToIntegrate.begin(), d.clumpsToIntegrate.end());

    // ghosts: what each block's rows and the mirror pairs (which every process computes) read of other blocks
    std::vector<std::uint8_t> everywhere(n, 0); // members of shared clumps: every process moves them
    for (std::int32_t c : d.sharedClumps)
        for (int s = st_.clumpBegin[c]; s < st_.clumpEnd[c]; ++s) everywhere[s] = 1;
    d.ghostSend.assign(size, {});
    d.ghostRecv.assign(size, {});
    d.crossSend.assign(size, {});
    d.crossRecv.assign(size, {});
    std::vector<std::vector<std::int32_t>> needs(size);
    for (std::size_t i = 0; i < n; ++i) {
        const auto ri = static_cast<std::size_t>(d.owner[i]);
        for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) {
            const std::int32_t j = st_.pairJ[p];
            const auto rj = static_cast<std::size_t>(d.owner[j]);
            if (rj == ri) continue;
            if (!everywhere[j]) needs[ri].push_back(j);
            if (ri == static_cast<std::size_t>(d.rank)) d.crossSend[rj].push_back(p);
            if (rj == static_cast<std::size_t>(d.rank)) d.crossRecv[ri].push_back(p);
        }
    }
    for (std::size_t k = 0; k < st_.mirrorI.size(); ++k)
        for (std::int32_t s : {st_.mirrorI[k], st_.mirrorJ[k]})
            if (!everywhere[s])
                for (std::size_t r = 0; r < size; ++r)
                    if (static_cast<std::size_t>(d.owner[s]) != r) needs[r].push_back(s);
    for (std::size_t r = 0; r < size; ++r) {
        std::sort(needs[r].begin(), needs[r].end());
        needs[r].erase(std::unique(needs[r].begin(), needs[r].end()), needs[r].end());
        for (std::int32_t s : needs[r]) {
            const auto from = static_cast<std::size_t>(d.owner[s]);
            if (r == static_cast<std::size_t>(d.rank)) d.ghostRecv[from].push_back(s);
            if (from == static_cast<std::size_t>(d.rank)) d.ghostSend[r].push_back(s);
        }
    }
}

namespace {

template <class T>
const std::byte* take(const std::byte* at, T& value) {
    std::memcpy(static_cast<void*>(&value), at, sizeof(T));
    return at + sizeof(T);
}

/// The shape of both per-step exchanges: the rows sendRows[r] of `columns` go to process r, and the rows
/// recvRows[r] are overwritten with what process r sends. Both sides derive the lists from the same
/// neighbour tables, so the rows need no index on the wire. The buffers keep their capacity from step
/// to step.
template <class... Columns>
void exchangeRows(Communicator& comm, std::vector<std::vector<std::byte>>& send,
                  std::vector<std::vector<std::byte>>& recv, const std::vector<std::vector<std::int32_t>>& sendRows,
                  const std::vector<std::vector<std::int32_t>>& recvRows, Columns&... columns) {
    constexpr std::size_t kRowBytes = (sizeof(typename Columns::value_type) + ...);
    const std::size_t size = sendRows.size();
    send.resize(size);
    recv.resize(size);
    for (std::size_t r = 0; r < size; ++r) {
        send[r].clear();
        send[r].reserve(sendRows[r].size() * kRowBytes);
        for (std::int32_t row : sendRows[r]) (put(send[r], columns[static_cast<std::size_t>(row)]), ...);
        recv[r].resize(recvRows[r].size() * kRowBytes);
    }
    {
        ParallelTraffic& traffic = parallelTraffic();
        Timed timed(traffic.stepSeconds);
        comm.exchange(send, recv);
        traffic.stepBytes += static_cast<double>(totalBytes(send) + totalBytes(recv));
    }
    for (std::size_t r = 0; r < size; ++r) {
        const std::byte* at = recv[r].data();
        for (std::int32_t row : recvRows[r]) ((at = take(at, columns[static_cast<std::size_t>(row)])), ...);
    }
}

} // namespace

void Simulation::exchangeGhosts() {
    Distribution& d = *dist_;
    exchangeRows(d.comm, d.sendBuffers, d.recvBuffers, d.ghostSend, d.ghostRecv, st_.position, st_.velocity, st_.spin);
}

void Simulation::exchangeCrossPairs() {
    Distribution& d = *dist_;
    exchangeRows(d.comm, d.sendBuffers, d.recvBuffers, d.crossSend, d.crossRecv, st_.pairForce, st_.pairTorqueJ);
}

void Simulation::shareSharedClumps() {
    // One message a step for all of it: each process's members of the shared clumps (force and torque
    // from its gather), and from process 0 the loads it evaluated. Small beds are bound by the number of
    // messages a step, not their size.
    Distribution& d = *dist_;
    if (d.sharedClumps.empty()) return;
    Timed timed(parallelTraffic().stepSeconds);
    const auto size = static_cast<std::size_t>(d.size);
    constexpr std::size_t kItem = 2 * sizeof(Vec3);
    const auto membersOf = [&](std::size_t r, std::int32_t c) {
        const auto lo = std::max(d.sphereBegin[r], static_cast<std::size_t>(st_.clumpBegin[c]));
        const auto hi = std::min(d.sphereBegin[r + 1], static_cast<std::size_t>(st_.clumpEnd[c]));
        return std::pair<std::size_t, std::size_t>{lo, std::max(lo, hi)};
    };
    std::vector<std::size_t> offset(size), bytes(size);
    std::size_t total = 0;
    for (std::size_t r = 0; r < size; ++r) {
        std::size_t items = r == 0 ? d.loadedClumps.size() : 0;
        for (std::int32_t c : d.sharedClumps) {
            const auto [lo, hi] = membersOf(r, c);
            items += hi - lo;
        }
        offset[r] = total;
        bytes[r] = items * kItem;
        total += bytes[r];
    }
    std::vector<std::byte> buffer(total);
    const auto pack = [&](std::byte*& at, const Vec3& a, const Vec3& b) {
        std::memcpy(at, a.data(), sizeof(Vec3));
        std::memcpy(at + sizeof(Vec3), b.data(), sizeof(Vec3));
        at += kItem;
    };
    std::byte* at = buffer.data() + offset[static_cast<std::size_t>(d.rank)];
    if (d.rank == 0)
        for (std::int32_t c : d.loadedClumps) pack(at, st_.clumpExternalForce[c], st_.clumpExternalTorque[c]);
    for (std::int32_t c : d.sharedClumps) {
        const auto [lo, hi] = membersOf(static_cast<std::size_t>(d.rank), c);
        for (std::size_t s = lo; s < hi; ++s) pack(at, st_.force[s], st_.torque[s]);
    }
    d.comm.allGatherBlocks(buffer.data(), offset, bytes);
    parallelTraffic().stepBytes += static_cast<double>(total);
    const auto unpack = [&](const std::byte*& from, Vec3& a, Vec3& b) {
        std::memcpy(a.data(), from, sizeof(Vec3));
        std::memcpy(b.data(), from + sizeof(Vec3), sizeof(Vec3));
        from += kItem;
    };
    for (std::size_t r = 0; r < size; ++r) {
        const std::byte* from = buffer.data() + offset[r];
        if (r == 0)
            for (std::int32_t c : d.loadedClumps) unpack(from, st_.clumpExternalForce[c], st_.clumpExternalTorque[c]);
        for (std::int32_t c : d.sharedClumps) {
            const auto [lo, hi] = membersOf(r, c);
            for (std::size_t s = lo; s < hi; ++s) unpack(from, st_.force[s], st_.torque[s]);
        }
    }
}

void Simulation::shareWallContactForces() {
    Distribution& d = *dist_;
    Timed timed(parallelTraffic().stepSeconds);
    const auto size = static_cast<std::size_t>(d.size);
    std::vector<std::size_t> first(size + 1);
    for (std::size_t r = 0; r <= size; ++r) first[r] = static_cast<std::size_t>(st_.wallStart[d.sphereBegin[r]]);
    shareColumn(d.comm, st_.wallContactForce, first, false);
}

void Simulation::reduceStepFlags() {
    Distribution& d = *dist_;
    struct Flags {
        std::int32_t rebuild, invalid, i, j;
        double ratio;
    } mine{st_.rebuildPending ? 1 : 0, bodiesInvalid_ ? 1 : 0, -1, -1, 0.0};
    for (const OverlapAlarm& alarm : alarms_)
        if (alarm.i >= 0 && alarm.ratio > mine.ratio) mine = Flags{mine.rebuild, mine.invalid, alarm.i, alarm.j, alarm.ratio};
    std::vector<Flags> all(static_cast<std::size_t>(d.size));
    {
        Timed timed(parallelTraffic().stepSeconds);
        d.comm.allGatherFixed(&mine, sizeof mine, all.data());
    }
    alarms_.clear();
    bool rebuild = false, invalid = false;
    for (const Flags& f : all) {
        rebuild = rebuild || f.rebuild;
        invalid = invalid || f.invalid;
        alarms_.push_back(OverlapAlarm{f.i, f.j, f.ratio});
    }
    st_.rebuildPending = rebuild;
    bodiesInvalid_ = invalid;
    if (invalid || std::any_of(all.begin(), all.end(), [](const Flags& f) { return f.i >= 0; }))
        shareState(false); // the diagnostic names bodies of any block
}

void Simulation::shareState(bool rootOnly) {
    Distribution& d = *dist_;
    ParallelTraffic& traffic = parallelTraffic();
    std::unique_ptr<Timed> timed;
    if (!rootOnly) {
        // the state round at a rebuild or an energy check; the one at the end of a call counts as the replica's
        ++traffic.shares;
        timed = std::make_unique<Timed>(traffic.shareSeconds);
    }
    const auto dynamicBytes = [&] {
        const std::size_t n = st_.radius.size(), pairs = st_.pairJ.size(), walls = st_.wallContactWall.size();
        return static_cast<double>(n * (7 * sizeof(Vec3) + 5 * sizeof(double)) + pairs * (3 * sizeof(Vec3) + 8) +
                                   walls * 2 * sizeof(Vec3) + st_.clumpMass.size() * (12 * sizeof(Vec3)));
    };
    (rootOnly ? traffic.replicaBytes : traffic.shareBytes) += dynamicBytes() * (rootOnly ? 1.0 : d.size - 1.0);
    Communicator& comm = d.comm;
    const auto size = static_cast<std::size_t>(d.size);
    const std::vector<std::size_t>& spheres = d.sphereBegin;
    for (auto* column : {&st_.position, &st_.velocity, &st_.spin, &st_.force, &st_.torque, &st_.previousVelocity, &st_.previousSpin})
        shareColumn(comm, *column, spheres, rootOnly);
    for (auto* column : {&st_.accFriction, &st_.accDashpot, &st_.accBondBreak, &st_.accDamping, &st_.accBoundary})
        shareColumn(comm, *column, spheres, rootOnly);
    std::vector<std::size_t> pairs(size + 1), walls(size + 1);
    for (std::size_t r = 0; r <= size; ++r) {
        pairs[r] = static_cast<std::size_t>(st_.pairStart[spheres[r]]);
        walls[r] = static_cast<std::size_t>(st_.wallStart[spheres[r]]);
    }
    for (auto* column : {&st_.pairShear, &st_.pairForce, &st_.pairTorqueJ}) shareColumn(comm, *column, pairs, rootOnly);
    for (auto* column : {&st_.pairTouching, &st_.pairBond}) shareColumn(comm, *column, pairs, rootOnly);
    for (auto* column : {&st_.wallContactShear, &st_.wallContactForce}) shareColumn(comm, *column, walls, rootOnly);
    const auto shareClumpColumn = [&](auto& column) {
        if (d.clumpsInOrder) return shareColumn(comm, column, d.clumpBegin, rootOnly);
        if (column.size() != d.clumpOrder.size()) return;
        std::remove_reference_t<decltype(column)> sorted(column.size());
        for (std::size_t k = 0; k < sorted.size(); ++k) sorted[k] = column[static_cast<std::size_t>(d.clumpOrder[k])];
        shareColumn(comm, sorted, d.clumpBegin, rootOnly);
        for (std::size_t k = 0; k < sorted.size(); ++k) column[static_cast<std::size_t>(d.clumpOrder[k])] = sorted[k];
    };
    for (auto* column : {&st_.clumpPosition, &st_.clumpVelocity, &st_.clumpSpin, &st_.clumpAngularMomentum, &st_.clumpForce,
                         &st_.clumpTorque, &st_.clumpExternalForce, &st_.clumpExternalTorque, &st_.clumpPreviousPosition,
                         &st_.clumpPreviousVelocity})
        shareClumpColumn(*column);
    for (auto* column : {&st_.clumpOrientation, &st_.clumpPreviousOrientation}) shareClumpColumn(*column);
    for (auto* column : {&st_.clumpDampingAcc, &st_.clumpWorkAcc}) shareClumpColumn(*column);

    // the bonds that broke since the last share, in the serial run's order: by step, then by bond
    const std::size_t fresh = st_.breaks.size() - d.breaksShared;
    std::vector<std::uint64_t> counts(size);
    const std::uint64_t mine = fresh;
    comm.allGatherFixed(&mine, sizeof mine, counts.data());
    std::vector<std::size_t> first(size + 1, 0);
    for (std::size_t r = 0; r < size; ++r) first[r + 1] = first[r] + counts[r];
    std::vector<BondBreak> merged(first.back());
    std::copy(st_.breaks.begin() + static_cast<std::ptrdiff_t>(d.breaksShared), st_.breaks.end(),
              merged.begin() + static_cast<std::ptrdiff_t>(first[static_cast<std::size_t>(d.rank)]));
    shareColumn(comm, merged, first, false);
    std::stable_sort(merged.begin(), merged.end(), [](const BondBreak& a, const BondBreak& b) {
        return a.step != b.step ? a.step < b.step : a.bond < b.bond;
    });
    st_.breaks.resize(d.breaksShared);
    for (const BondBreak& record : merged) {
        st_.bonds[record.bond].state = record.mode;
        st_.breaks.push_back(record);
    }
    d.breaksShared = st_.breaks.size();
    brokenTension_ = brokenShear_ = 0;
    for (const BondBreak& b : st_.breaks) (b.mode == BondState::BrokenShear ? brokenShear_ : brokenTension_)++;
    // the walls' totals from every block's contacts, summed as updateWalls sums them
    for (Wall& wall : st_.walls) wall.force.setZero();
    for (std::size_t k = 0; k < st_.wallContactWall.size(); ++k) st_.walls[st_.wallContactWall[k]].force += st_.wallContactForce[k];
}

} // namespace bdem::core
