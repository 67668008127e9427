#include "mpi_job.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <limits>
#include <thread>
#include <utility>

#include "core/error.h"
#include "core/strings.h"

#ifdef STRATA_WITH_MPI
#include <mpi.h>
#include <sched.h>
#endif

namespace strata::cli {

namespace {

std::optional<int> environmentInt(const char* name) {
    const char* text = std::getenv(name);
    if (!text || !*text)
        return std::nullopt;
    char* end = nullptr;
    const long value = std::strtol(text, &end, 10);
    if (*end != '\0' || value < 0 || value > (1 << 24))
        return std::nullopt;
    return static_cast<int>(value);
}

}  // namespace

std::optional<LaunchRanks> launchRanks() {
    for (const auto& [rankName, sizeName] :
         {std::pair{"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"},
          std::pair{"PMIX_RANK", "PMIX_SIZE"}, std::pair{"PMI_RANK", "PMI_SIZE"}}) {
        const auto rank = environmentInt(rankName);
        if (!rank)
            continue;
        // PMIx does not always export a size; the job's size is then MPI's to tell.
        const auto size = environmentInt(sizeName);
        return LaunchRanks{*rank, size ? *size : 0};
    }
    return std::nullopt;
}

#ifdef STRATA_WITH_MPI

bool builtWithMpi() {
    return true;
}

namespace {

enum Tag : int { kProgressTag = 1, kOutcomeTag = 2, kExitTag = 3, kReadyTag = 4, kVerdictTag = 5 };

// A frame's readiness, rank -> 0: 1 rendered, 0 failed. The verdict, 0 -> every rank: the
// number of failed ranks and the first of them (rank 0 failing sends {1, 0} unasked).

using Clock = std::chrono::steady_clock;

Json outcomeJson(const RankOutcome& o) {
    return {{"exitCode", o.exitCode}, {"itemsDone", o.itemsDone}, {"message", o.message},
            {"failedAt", o.failedAt}, {"unwritten", o.unwritten}, {"statistics", o.statistics},
            {"stopped", o.stopped}};
}

RankOutcome outcomeFromJson(const Json& j) {
    RankOutcome o;
    o.exitCode = j.at("exitCode").get<int>();
    o.itemsDone = j.at("itemsDone").get<int>();
    o.message = j.at("message").get<std::string>();
    o.failedAt = j.at("failedAt").get<std::string>();
    o.unwritten = j.at("unwritten").get<std::vector<std::string>>();
    o.statistics = j.at("statistics");
    o.stopped = j.value("stopped", false);
    return o;
}

}  // namespace

struct MpiJob::Impl {
    int rank = 0;
    int size = 1;
    double timeout = 600.0;
    int done = 0;  // rank 0: items finished in the whole job
    std::uint64_t bytesSent = 0;
    // Non-blocking sends stay in flight until finish(); their buffers must outlive them.
    std::deque<double> progressBuffers;
    std::deque<int> smallBuffers;  // readiness and verdicts in flight
    std::deque<MPI_Request> requests;
    bool announced = false;
    int nodeRanks = 1;
    int rasterizerThreads = -1;
    // Rank 0: a rank's word for the next frame's agreement that came while rank 0 watched for
    // failures during a reduction (-1: none).
    std::vector<int> early;

    void sendSmall(const int* values, int count, int to, int tag) {
        for (int i = 0; i < count; ++i)
            smallBuffers.push_back(values[i]);
        // A deque keeps its elements in place, but not contiguous across blocks: one send per
        // value keeps every buffer valid until finish().
        for (int i = 0; i < count; ++i) {
            requests.emplace_back();
            MPI_Isend(&smallBuffers[smallBuffers.size() - std::size_t(count) + std::size_t(i)], 1,
                      MPI_INT, to, tag + 10 * i, MPI_COMM_WORLD, &requests.back());
            bytesSent += sizeof(int);
        }
    }

    // Waits for every request in `pending` within the time limit; `who(i)` names the rank of
    // request i for the time-out message.
    void waitAll(std::vector<MPI_Request>& pending, const std::function<int(std::size_t)>& peerOf,
                 const std::string& what) {
        waitUntil(
            pending,
            [&] {
                return std::all_of(pending.begin(), pending.end(),
                                   [](const MPI_Request& r) { return r == MPI_REQUEST_NULL; });
            },
            peerOf, what);
    }

    // Polls `pending` until finished() says so (after each sweep), bounded by the job's timeout:
    // past it the job is aborted naming the ranks of the requests still pending (`peerOf`).
    void waitUntil(std::vector<MPI_Request>& pending, const std::function<bool()>& finished,
                   const std::function<int(std::size_t)>& peerOf, const std::string& what) {
        const auto deadline = Clock::now() + std::chrono::duration<double>(timeout);
        for (;;) {
            for (MPI_Request& request : pending) {
                if (request == MPI_REQUEST_NULL)
                    continue;
                int flag = 0;
                MPI_Test(&request, &flag, MPI_STATUS_IGNORE);
            }
            if (finished())
                return;
            if (Clock::now() > deadline) {
                std::vector<std::string> silent;
                for (std::size_t i = 0; i < pending.size(); ++i) {
                    const std::string r = std::to_string(peerOf(i));
                    if (pending[i] != MPI_REQUEST_NULL &&
                        std::find(silent.begin(), silent.end(), r) == silent.end())
                        silent.push_back(r);
                }
                abortJob("no word from rank(s) " + joinList(silent) + " for " +
                         formatNumber(timeout) + " s (--mpi-timeout) " + what);
            }
            std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
    }

    // Cancels a receive still pending; true when its message had come after all.
    static bool cancelReceive(MPI_Request& request) {
        if (request == MPI_REQUEST_NULL)
            return false;
        MPI_Cancel(&request);
        MPI_Status status;
        MPI_Wait(&request, &status);
        int cancelled = 0;
        MPI_Test_cancelled(&status, &cancelled);
        return !cancelled;
    }

    [[noreturn]] void abortJob(const std::string& message) const {
        std::fprintf(stderr, "strata: error: rank %d: %s; aborting the job\n", rank,
                     oneLine(message).c_str());
        std::fflush(stderr);
        MPI_Abort(MPI_COMM_WORLD, 1);
        std::abort();
    }

    // Rank 0: receives every progress message waiting, without blocking.
    void drainProgress(int total, const std::function<void(int, int, double)>& progress) {
        for (;;) {
            int flag = 0;
            MPI_Status status;
            MPI_Iprobe(MPI_ANY_SOURCE, kProgressTag, MPI_COMM_WORLD, &flag, &status);
            if (!flag)
                return;
            double ms = 0.0;
            MPI_Recv(&ms, 1, MPI_DOUBLE, status.MPI_SOURCE, kProgressTag, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
            progress(++done, total, ms);
        }
    }

    // Every send of this rank completed, within the time limit.
    void completeSends() {
        const auto deadline = Clock::now() + std::chrono::duration<double>(timeout);
        while (!requests.empty()) {
            int flag = 0;
            MPI_Test(&requests.front(), &flag, MPI_STATUS_IGNORE);
            if (flag) {
                requests.pop_front();
                continue;
            }
            if (Clock::now() > deadline)
                abortJob("rank 0 took no message for " + formatNumber(timeout) + " s");
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
    }
};

void MpiJob::announceFailure() {
    Impl& m = *impl_;
    if (m.announced || m.size == 1)
        return;
    m.announced = true;
    if (m.rank != 0) {
        const int failed = 0;
        m.sendSmall(&failed, 1, 0, kReadyTag);
        return;
    }
    const int verdict[2] = {1, 0};
    for (int r = 1; r < m.size; ++r)
        m.sendSmall(verdict, 2, r, kVerdictTag);
}

namespace {

JobAbandoned abandoned(int failedRank, int failedCount) {
    return JobAbandoned(
        "stopped: rank " + std::to_string(failedRank) +
        (failedCount > 1 ? " and " + std::to_string(failedCount - 1) + " more" : std::string()) +
        " failed, and every data-parallel frame needs every rank");
}

}  // namespace

void MpiJob::agreeFrameReady() {
    Impl& m = *impl_;
    if (m.size == 1)
        return;
    int verdict[2] = {0, -1};
    if (m.rank != 0) {
        const int ready = 1;
        m.sendSmall(&ready, 1, 0, kReadyTag);
        std::vector<MPI_Request> pending(2);
        MPI_Irecv(&verdict[0], 1, MPI_INT, 0, kVerdictTag, MPI_COMM_WORLD, &pending[0]);
        MPI_Irecv(&verdict[1], 1, MPI_INT, 0, kVerdictTag + 10, MPI_COMM_WORLD, &pending[1]);
        m.waitAll(
            pending, [](std::size_t) { return 0; }, "before a data-parallel frame");
    } else {
        std::vector<int> states(std::size_t(m.size), 0);
        std::vector<MPI_Request> pending(std::size_t(m.size - 1), MPI_REQUEST_NULL);
        m.early.resize(std::size_t(m.size), -1);
        for (int r = 1; r < m.size; ++r) {
            if (m.early[std::size_t(r)] >= 0) {  // heard during a reduction
                states[std::size_t(r)] = std::exchange(m.early[std::size_t(r)], -1);
                continue;
            }
            MPI_Irecv(&states[std::size_t(r)], 1, MPI_INT, r, kReadyTag, MPI_COMM_WORLD,
                      &pending[std::size_t(r - 1)]);
        }
        m.waitAll(
            pending, [](std::size_t i) { return int(i) + 1; }, "before a data-parallel frame");
        for (int r = 1; r < m.size; ++r) {
            if (states[std::size_t(r)] != 1) {
                if (verdict[0]++ == 0)
                    verdict[1] = r;
            }
        }
        for (int r = 1; r < m.size; ++r)
            m.sendSmall(verdict, 2, r, kVerdictTag);
    }
    if (verdict[0] > 0)
        throw abandoned(verdict[1], verdict[0]);
}

void MpiJob::reduce(std::vector<double>& values, bool maximum, int tag, const std::string& what) {
    Impl& m = *impl_;
    if (m.size == 1 || values.empty())
        return;
    const std::size_t n = values.size();
    const int bytes = int(n * sizeof(double));
    if (m.rank != 0) {
        exchange({{0, tag, values.data(), std::size_t(bytes)}}, {},
                 "sending " + what + " to rank 0");
        // The result, or rank 0's word that a rank failed (what announceFailure sends).
        int verdict[2] = {0, -1};
        std::vector<MPI_Request> pending(3);
        MPI_Irecv(values.data(), bytes, MPI_BYTE, 0, tag + 1, MPI_COMM_WORLD, &pending[0]);
        MPI_Irecv(&verdict[0], 1, MPI_INT, 0, kVerdictTag, MPI_COMM_WORLD, &pending[1]);
        MPI_Irecv(&verdict[1], 1, MPI_INT, 0, kVerdictTag + 10, MPI_COMM_WORLD, &pending[2]);
        m.waitUntil(
            pending,
            [&] {
                return pending[0] == MPI_REQUEST_NULL ||
                       (pending[1] == MPI_REQUEST_NULL && pending[2] == MPI_REQUEST_NULL);
            },
            [](std::size_t) { return 0; }, "receiving " + what);
        const bool failed = pending[1] == MPI_REQUEST_NULL || Impl::cancelReceive(pending[1]);
        Impl::cancelReceive(pending[2]);
        if (failed) {
            Impl::cancelReceive(pending[0]);
            throw abandoned(verdict[1], std::max(verdict[0], 1));
        }
        return;
    }
    // Rank 0: every rank's values, or a failure announcement from any of them.
    std::vector<double> theirs(std::size_t(m.size - 1) * n);
    std::vector<int> states(std::size_t(m.size), -1);
    std::vector<MPI_Request> pending(std::size_t(2 * (m.size - 1)));
    for (int r = 1; r < m.size; ++r) {
        MPI_Irecv(theirs.data() + std::size_t(r - 1) * n, bytes, MPI_BYTE, r, tag, MPI_COMM_WORLD,
                  &pending[std::size_t(r - 1)]);
        MPI_Irecv(&states[std::size_t(r)], 1, MPI_INT, r, kReadyTag, MPI_COMM_WORLD,
                  &pending[std::size_t(m.size - 1 + r - 1)]);
    }
    const auto gathered = [&] {
        for (int r = 1; r < m.size; ++r)
            if (pending[std::size_t(r - 1)] != MPI_REQUEST_NULL)
                return false;
        return true;
    };
    const auto heard = [&] {
        for (int r = 1; r < m.size; ++r)
            if (pending[std::size_t(m.size - 1 + r - 1)] == MPI_REQUEST_NULL)
                return true;
        return false;
    };
    m.waitUntil(
        pending, [&] { return gathered() || heard(); },
        [&](std::size_t i) { return int(i % std::size_t(m.size - 1)) + 1; }, "gathering " + what);
    int failedRank = -1, failedCount = 0;
    m.early.resize(std::size_t(m.size), -1);
    for (int r = 1; r < m.size; ++r) {
        MPI_Request& watch = pending[std::size_t(m.size - 1 + r - 1)];
        const bool came = watch == MPI_REQUEST_NULL || Impl::cancelReceive(watch);
        if (!came)
            continue;
        if (states[std::size_t(r)] == 1) {
            m.early[std::size_t(r)] = 1;  // ready for the next frame: kept for its agreement
        } else if (failedCount++ == 0) {
            failedRank = r;
        }
    }
    if (failedCount > 0) {
        for (int r = 1; r < m.size; ++r)
            Impl::cancelReceive(pending[std::size_t(r - 1)]);
        m.announced = true;
        const int verdict[2] = {failedCount, failedRank};
        for (int r = 1; r < m.size; ++r)
            m.sendSmall(verdict, 2, r, kVerdictTag);
        throw abandoned(failedRank, failedCount);
    }
    for (int r = 1; r < m.size; ++r) {
        for (std::size_t i = 0; i < n; ++i) {
            const double v = theirs[std::size_t(r - 1) * n + i];
            values[i] = maximum ? std::max(values[i], v) : values[i] + v;
        }
    }
    std::vector<Transfer> sends;
    for (int r = 1; r < m.size; ++r)
        sends.push_back({r, tag + 1, values.data(), std::size_t(bytes)});
    exchange(sends, {}, "sending " + what);
}

void MpiJob::exchange(const std::vector<Transfer>& sends, const std::vector<Transfer>& receives,
                      const std::string& what) {
    Impl& m = *impl_;
    std::vector<MPI_Request> pending;
    std::vector<int> peers;
    auto check = [&](const Transfer& t) {
        if (t.bytes > std::size_t(std::numeric_limits<int>::max()))
            throw Error("data-parallel run: a message of " + std::to_string(t.bytes) + " bytes " +
                        what + " is more than one MPI message holds");
    };
    for (const Transfer& t : receives) {
        check(t);
        pending.emplace_back();
        peers.push_back(t.peer);
        MPI_Irecv(t.data, int(t.bytes), MPI_BYTE, t.peer, t.tag, MPI_COMM_WORLD, &pending.back());
    }
    for (const Transfer& t : sends) {
        check(t);
        pending.emplace_back();
        peers.push_back(t.peer);
        MPI_Isend(t.data, int(t.bytes), MPI_BYTE, t.peer, t.tag, MPI_COMM_WORLD, &pending.back());
        m.bytesSent += t.bytes;
    }
    m.waitAll(
        pending, [&](std::size_t i) { return peers[i]; }, what);
}

MpiJob::MpiJob(double timeoutSeconds) : impl_(std::make_unique<Impl>()) {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised)
        MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &impl_->rank);
    MPI_Comm_size(MPI_COMM_WORLD, &impl_->size);
    impl_->timeout = timeoutSeconds;
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, impl_->rank, MPI_INFO_NULL, &node);
    MPI_Comm_size(node, &impl_->nodeRanks);
    MPI_Comm_free(&node);
    // llvmpipe starts a rasterizer thread per core of the machine in every process, so ranks
    // sharing a machine would run ranks x cores of them. Unless the user set LP_NUM_THREADS,
    // each rank gets its share of the cores it may run on (all of them shared by the node's
    // ranks, or those it is bound to); a share of one core or less rasterizes on the rank's own
    // thread (0). Measured, 4 ranks on 2 cores, the 640^3 ball at 400x400 (bench/mpi_pieces.sh):
    // render 3.8 s instead of 4.2 s a rank, peak 480 MB instead of 555 MB (llvmpipe's binned
    // scenes in flight). Set before the OpenGL context is made, which reads it; other drivers
    // ignore it.
    if (!std::getenv("LP_NUM_THREADS")) {
        const int machine = std::max(1, int(std::thread::hardware_concurrency()));
        int mine = machine;
        cpu_set_t set;
        if (sched_getaffinity(0, sizeof(set), &set) == 0)
            mine = std::max(1, CPU_COUNT(&set));
        const int share = mine < machine ? mine : machine / std::max(1, impl_->nodeRanks);
        impl_->rasterizerThreads = share <= 1 ? 0 : share;
        setenv("LP_NUM_THREADS", std::to_string(impl_->rasterizerThreads).c_str(), 0);
    }
}

int MpiJob::ranksOnThisNode() const {
    return impl_->nodeRanks;
}

int MpiJob::rasterizerThreads() const {
    return impl_->rasterizerThreads;
}

MpiJob::~MpiJob() {
    impl_->completeSends();
    MPI_Finalize();
}

int MpiJob::rank() const {
    return impl_->rank;
}

int MpiJob::size() const {
    return impl_->size;
}

std::uint64_t MpiJob::bytesSent() const {
    return impl_->bytesSent;
}

void MpiJob::itemDone(double milliseconds, int total,
                      const std::function<void(int, int, double)>& progress) {
    if (impl_->rank == 0) {
        progress(++impl_->done, total, milliseconds);
        impl_->drainProgress(total, progress);
        return;
    }
    impl_->progressBuffers.push_back(milliseconds);
    impl_->requests.emplace_back();
    MPI_Isend(&impl_->progressBuffers.back(), 1, MPI_DOUBLE, 0, kProgressTag, MPI_COMM_WORLD,
              &impl_->requests.back());
    impl_->bytesSent += sizeof(double);
}

int MpiJob::finish(const RankOutcome& mine, int total,
                   const std::function<void(int, int, double)>& progress,
                   std::vector<RankOutcome>* all) {
    Impl& m = *impl_;
    const auto limit = std::chrono::duration<double>(m.timeout);
    if (m.rank != 0) {
        const std::string text = outcomeJson(mine).dump();
        MPI_Request request;
        MPI_Isend(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kOutcomeTag,
                  MPI_COMM_WORLD, &request);
        m.bytesSent += text.size();
        m.requests.push_back(request);
        int code = 1;
        MPI_Request exitRequest;
        MPI_Irecv(&code, 1, MPI_INT, 0, kExitTag, MPI_COMM_WORLD, &exitRequest);
        const auto deadline = Clock::now() + limit;
        for (int flag = 0; !flag;) {
            MPI_Test(&exitRequest, &flag, MPI_STATUS_IGNORE);
            if (!flag && Clock::now() > deadline) {
                m.abortJob("no word from rank 0 for " + formatNumber(m.timeout) +
                           " s at the end of the job");
            }
            if (!flag)
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        m.completeSends();
        return code;
    }

    std::vector<std::optional<RankOutcome>> outcomes(m.size);
    outcomes[0] = mine;
    int missing = m.size - 1;
    auto deadline = Clock::now() + limit;
    while (missing > 0) {
        m.drainProgress(total, progress);
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, kOutcomeTag, MPI_COMM_WORLD, &flag, &status);
        if (flag) {
            int count = 0;
            MPI_Get_count(&status, MPI_CHAR, &count);
            std::string text(static_cast<std::size_t>(count), '\0');
            MPI_Recv(text.data(), count, MPI_CHAR, status.MPI_SOURCE, kOutcomeTag, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
            outcomes[status.MPI_SOURCE] = outcomeFromJson(Json::parse(text));
            --missing;
            deadline = Clock::now() + limit;
            continue;
        }
        if (Clock::now() > deadline) {
            std::vector<std::string> silent;
            for (int r = 1; r < m.size; ++r) {
                if (!outcomes[r])
                    silent.push_back(std::to_string(r));
            }
            m.abortJob("no word from rank(s) " + joinList(silent) + " for " +
                       formatNumber(m.timeout) + " s (--mpi-timeout)");
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }

    // Progress messages may arrive after their rank's outcome (another tag): wait for them, so
    // the progress line ends at the job's count.
    int itemsDone = 0;
    for (const auto& o : outcomes)
        itemsDone += o->itemsDone;
    deadline = Clock::now() + limit;
    while (m.done < itemsDone) {
        m.drainProgress(total, progress);
        if (m.done >= itemsDone)
            break;
        if (Clock::now() > deadline)
            m.abortJob("progress messages lost: " + std::to_string(m.done) + " of " +
                       std::to_string(itemsDone) + " frames counted");
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }

    // The same failure on every rank (a bad workspace, a bad option) reads as it does on one
    // process; different ones are named by rank and frame.
    int code = 0;
    bool same = mine.exitCode != 0;
    for (const auto& o : outcomes) {
        code = std::max(code, o->exitCode);
        same = same && o->exitCode == mine.exitCode && o->message == mine.message &&
               o->failedAt.empty() && !o->stopped;
    }
    int stopped = 0;
    for (const auto& o : outcomes)
        stopped += o->stopped ? 1 : 0;
    if (same) {
        std::fprintf(stderr, "strata: %s: %s\n", code == 2 ? "usage error" : "error",
                     oneLine(mine.message).c_str());
    } else {
        int failed = 0;
        for (int r = 0; r < m.size; ++r) {
            const RankOutcome& o = *outcomes[r];
            if (o.exitCode == 0 || o.stopped)
                continue;
            ++failed;
            std::string where = "rank " + std::to_string(r);
            if (!o.failedAt.empty())
                where += ", " + o.failedAt;
            const std::string unwritten = o.unwritten.empty()
                                              ? std::string()
                                              : " (not written: " + joinList(o.unwritten) + ")";
            std::fprintf(stderr, "strata: error: %s: %s%s\n", where.c_str(),
                         oneLine(o.message).c_str(), unwritten.c_str());
        }
        if (failed > 0 && stopped > 0) {
            std::fprintf(stderr,
                         "strata: %d of %d ranks failed; the other %d stopped with them (every "
                         "data-parallel frame needs every rank)\n",
                         failed, m.size, stopped);
        } else if (failed > 0) {
            std::fprintf(stderr, "strata: %d of %d ranks failed; the others finished\n", failed,
                         m.size);
        }
    }
    std::fflush(stderr);
    // The exit code to every rank: mpirun then sees the same status from all of them.
    std::vector<int> codes(m.size, code);
    for (int r = 1; r < m.size; ++r) {
        m.requests.emplace_back();
        MPI_Isend(&codes[r], 1, MPI_INT, r, kExitTag, MPI_COMM_WORLD, &m.requests.back());
        m.bytesSent += sizeof(int);
    }
    m.completeSends();
    if (all) {
        all->clear();
        for (auto& o : outcomes)
            all->push_back(std::move(*o));
    }
    return code;
}

#else  // built without MPI

bool builtWithMpi() {
    return false;
}

struct MpiJob::Impl {};

MpiJob::MpiJob(double) {
    throw Error(
        "strata was built without MPI (CMake found no MPI), but runs under an MPI "
        "launcher: build it with libopenmpi-dev installed, or run it without mpirun");
}

MpiJob::~MpiJob() = default;
int MpiJob::rank() const {
    return 0;
}
int MpiJob::size() const {
    return 1;
}
int MpiJob::ranksOnThisNode() const {
    return 1;
}
int MpiJob::rasterizerThreads() const {
    return -1;
}
std::uint64_t MpiJob::bytesSent() const {
    return 0;
}
void MpiJob::itemDone(double, int, const std::function<void(int, int, double)>&) {}
int MpiJob::finish(const RankOutcome& mine, int, const std::function<void(int, int, double)>&,
                   std::vector<RankOutcome>*) {
    return mine.exitCode;
}
void MpiJob::agreeFrameReady() {}
void MpiJob::announceFailure() {}
void MpiJob::exchange(const std::vector<Transfer>&, const std::vector<Transfer>&,
                      const std::string&) {}
void MpiJob::reduce(std::vector<double>&, bool, int, const std::string&) {}

#endif

}  // namespace strata::cli
