#pragma once

// One `strata run` process among the ranks of an MPI job (mpirun, srun): its rank, the job's
// progress on rank 0, and the end of the job where rank 0 gathers every rank's outcome and
// prints the failures. Every wait is bounded: no word from the other ranks for `timeout`
// seconds aborts the whole job (MPI_Abort) with a message, so a hung or lost rank never hangs
// the job.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/json_format.h"

namespace strata::cli {

// The rank and size a launcher gave this process (OpenMPI's OMPI_COMM_WORLD_RANK/SIZE, PMIx's
// PMIX_RANK as under `srun --mpi=pmix`, PMI's PMI_RANK/PMI_SIZE), or nullopt when it was not
// started by one: then MPI is never initialised and strata runs as one process.
struct LaunchRanks {
    int rank = 0;
    int size = 1;
};
std::optional<LaunchRanks> launchRanks();

// Whether this strata was built with MPI (find_package(MPI) found it).
bool builtWithMpi();

// What one rank did: exitCode 0 (all its items), 1 (runtime error), 2 (usage error); the item
// it failed at ("frame 3", "frame 3 look.opacity=0.4"; empty: outside an item) and the items it
// left unwritten; its statistics.
struct RankOutcome {
    int exitCode = 0;
    int itemsDone = 0;
    std::string message;
    std::string failedAt;
    std::vector<std::string> unwritten;
    Json statistics = Json::object();
    // Data-parallel: the rank stopped because another one failed (JobAbandoned); it is not
    // reported as a failure of its own.
    bool stopped = false;
};

// Thrown on a healthy rank of a data-parallel job when another rank failed: every frame needs
// every rank, so the job stops.
class JobAbandoned : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// One non-blocking transfer of bytes with another rank (MpiJob::exchange): floats, counts and
// compressed images alike travel as bytes, so nothing is converted on the way.
struct Transfer {
    int peer = 0;
    int tag = 0;
    void* data = nullptr;
    std::size_t bytes = 0;
};

class MpiJob {
public:
    // MPI_Init; throws strata::Error when this strata was built without MPI.
    explicit MpiJob(double timeoutSeconds);
    ~MpiJob();  // MPI_Finalize
    MpiJob(const MpiJob&) = delete;
    MpiJob& operator=(const MpiJob&) = delete;

    int rank() const;
    int size() const;
    // The ranks of the job on this rank's machine (MPI_COMM_TYPE_SHARED).
    int ranksOnThisNode() const;
    // The rasterizer threads Mesa's llvmpipe was told to start in this rank (LP_NUM_THREADS),
    // or -1 where the user set it (see the constructor).
    int rasterizerThreads() const;

    // After each of this rank's items: rank 0 counts it and those other ranks finished since,
    // and calls `progress(done, total, milliseconds)`; another rank tells rank 0 (non-blocking).
    void itemDone(double milliseconds, int total,
                  const std::function<void(int, int, double)>& progress);

    // The end of the job, on every rank: rank 0 waits for every outcome (still showing
    // progress), prints each failing rank's message with its rank and frame, tells the others
    // the job's exit code and returns it; the others send theirs and return that code. Fills
    // `all` on rank 0 with every rank's outcome, in rank order.
    int finish(const RankOutcome& mine, int total,
               const std::function<void(int, int, double)>& progress,
               std::vector<RankOutcome>* all = nullptr);

    // Bytes this rank has sent so far.
    std::uint64_t bytesSent() const;

    // Data-parallel frames. Before the ranks exchange a frame's images they agree that every
    // one of them rendered it: each rank but 0 tells rank 0, which tells every rank the
    // verdict. Returns when all are ready; throws JobAbandoned naming the failed rank(s)
    // otherwise. A rank that fails calls announceFailure() instead, so that nobody waits for
    // it: to rank 0, or from rank 0 to every rank.
    void agreeFrameReady();
    void announceFailure();
    // Posts every receive and send (tags from kFirstExchangeTag up) and waits until all are
    // complete; `what` names the step in the time-out message. Bounded like every wait here.
    void exchange(const std::vector<Transfer>& sends, const std::vector<Transfer>& receives,
                  const std::string& what);
    static constexpr int kFirstExchangeTag = 100;
    // Every rank's values reduced element by element (the maximum, or the sum in rank order)
    // and the result on every rank: rank 0 receives them (tag), reduces and sends the result
    // back (tag + 1). A failure stops it at once, as at a frame's agreement: rank 0 waits for
    // the values or a rank's announceFailure(), and tells the others; they wait for the result
    // or that verdict. Throws JobAbandoned naming the failed rank on every healthy rank.
    void reduce(std::vector<double>& values, bool maximum, int tag, const std::string& what);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace strata::cli
