#include "bdem/parallel/MpiSession.h"

#include "bdem/base/Error.h"

#include <mpi.h>

#include <climits>
#include <cstdlib>
#include <string>

namespace bdem::parallel {

namespace {

int asCount(std::size_t bytes) {
    if (bytes > static_cast<std::size_t>(INT_MAX))
        throw Error("MPI: a message of " + std::to_string(bytes) + " bytes is above MPI's 2 GiB count; use more processes");
    return static_cast<int>(bytes);
}

void check(int code, const char* what) {
    if (code == MPI_SUCCESS) return;
    char text[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(code, text, &length);
    throw Error(std::string("MPI: ") + what + " failed: " + std::string(text, static_cast<std::size_t>(length)));
}

class MpiCommunicator final : public Communicator {
public:
    MpiCommunicator() {
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
    int rank() const override { return rank_; }
    int size() const override { return size_; }

    void broadcast(std::vector<std::byte>& data, int root) override {
        unsigned long long length = data.size();
        check(MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD), "broadcast");
        data.resize(static_cast<std::size_t>(length));
        // in pieces below MPI's int count, so a large state goes whole
        constexpr std::size_t piece = std::size_t(1) << 30;
        for (std::size_t at = 0; at < data.size(); at += piece)
            check(MPI_Bcast(data.data() + at, asCount(std::min(piece, data.size() - at)), MPI_BYTE, root, MPI_COMM_WORLD),
                  "broadcast");
    }
    void broadcastFixed(void* data, std::size_t bytes, int root) override {
        check(MPI_Bcast(data, asCount(bytes), MPI_BYTE, root, MPI_COMM_WORLD), "broadcast");
    }
    void allGatherBlocks(void* buffer, const std::vector<std::size_t>& offset, const std::vector<std::size_t>& bytes) override {
        std::vector<int> counts, displacements;
        toCounts(offset, bytes, counts, displacements);
        check(MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_BYTE, buffer, counts.data(), displacements.data(), MPI_BYTE, MPI_COMM_WORLD),
              "allgather");
    }
    void gatherBlocks(void* buffer, const std::vector<std::size_t>& offset, const std::vector<std::size_t>& bytes, int root) override {
        std::vector<int> counts, displacements;
        toCounts(offset, bytes, counts, displacements);
        auto* base = static_cast<std::byte*>(buffer);
        if (rank_ == root)
            check(MPI_Gatherv(MPI_IN_PLACE, 0, MPI_BYTE, base, counts.data(), displacements.data(), MPI_BYTE, root, MPI_COMM_WORLD),
                  "gather");
        else
            check(MPI_Gatherv(base + offset[static_cast<std::size_t>(rank_)], counts[static_cast<std::size_t>(rank_)], MPI_BYTE,
                              nullptr, nullptr, nullptr, MPI_BYTE, root, MPI_COMM_WORLD),
                  "gather");
    }
    void allGatherFixed(const void* mine, std::size_t bytes, void* all) override {
        check(MPI_Allgather(mine, asCount(bytes), MPI_BYTE, all, asCount(bytes), MPI_BYTE, MPI_COMM_WORLD), "allgather");
    }
    void exchange(const std::vector<std::vector<std::byte>>& send, std::vector<std::vector<std::byte>>& recv) override {
        std::vector<MPI_Request> requests;
        requests.reserve(2 * static_cast<std::size_t>(size_));
        for (int r = 0; r < size_; ++r) {
            auto& in = recv[static_cast<std::size_t>(r)];
            if (r != rank_ && !in.empty()) {
                requests.emplace_back();
                check(MPI_Irecv(in.data(), asCount(in.size()), MPI_BYTE, r, kExchangeTag, MPI_COMM_WORLD, &requests.back()),
                      "receive");
            }
        }
        for (int r = 0; r < size_; ++r) {
            const auto& out = send[static_cast<std::size_t>(r)];
            if (r != rank_ && !out.empty()) {
                requests.emplace_back();
                check(MPI_Isend(out.data(), asCount(out.size()), MPI_BYTE, r, kExchangeTag, MPI_COMM_WORLD, &requests.back()),
                      "send");
            }
        }
        check(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE), "wait");
    }

private:
    static constexpr int kExchangeTag = 17;
    void toCounts(const std::vector<std::size_t>& offset, const std::vector<std::size_t>& bytes, std::vector<int>& counts,
                  std::vector<int>& displacements) const {
        counts.resize(static_cast<std::size_t>(size_));
        displacements.resize(static_cast<std::size_t>(size_));
        for (std::size_t r = 0; r < counts.size(); ++r) {
            counts[r] = asCount(bytes[r]);
            displacements[r] = asCount(offset[r]);
        }
    }
    int rank_ = 0, size_ = 1;
};

} // namespace

bool launchedByMpirun() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"})
        if (std::getenv(name)) return true;
    return false;
}

MpiSession::MpiSession(int& argc, char**& argv) {
    int provided = 0;
    // only the thread that called MPI_Init talks to MPI; the OpenMP threads never do
    check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "init");
    world_ = std::make_shared<MpiCommunicator>();
    setParallelCommunicator(world_);
}

MpiSession::~MpiSession() {
    setParallelCommunicator(nullptr);
    world_.reset();
    MPI_Finalize();
}

int MpiSession::rank() const { return world_->rank(); }
int MpiSession::size() const { return world_->size(); }

void MpiSession::abortAll(int code) {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);
}

} // namespace bdem::parallel
