#pragma once

// Data-parallel rendering (`strata run --distribute data`, issue 16): the compositing of the
// ranks' premultiplied images across the ranks (radix-k with active-pixel compression: binary
// swap for a power-of-two rank count; the transfers are MpiJob's, apps/mpi_job.h) and the run
// of a network
// brick by brick. The algorithms that need no MPI (the k-d tree of bricks, the visibility
// order, compositing in order, the CPU downsample) are in modules/algorithm/bricks.h.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "algorithm/bricks.h"
#include "core/execution_plan.h"
#include "core/json_format.h"
#include "data/camera.h"
#include "data/mesh.h"

namespace strata {
class Network;
struct Volume;
}  // namespace strata

namespace strata::cli {

class MpiJob;

// What a rank's compositing did, for --stats.
struct CompositeFigures {
    std::string method;  // radixKName: "binary swap", "direct send", "radix-k 3x2", "none"
    double milliseconds = 0.0;
    std::uint64_t bytesSent = 0;          // compressed, with the sizes sent ahead
    std::uint64_t uncompressedBytes = 0;  // what the same pieces take uncompressed
    int rounds = 0;
};

// Composites the ranks' images over MPI (job null: one rank, nothing to do). `image` is this
// rank's (kPixelFloats a pixel); on rank 0 it becomes the whole composite, on the others its
// content is unspecified afterwards. Every wait is bounded by the job's timeout.
void compositeAcrossRanks(MpiJob* job, const BrickTree& tree, const Camera& camera,
                          std::vector<float>& image, CompositeFigures& figures);

// Rank 0's summary of the ranks' data-parallel statistics (their statistics() objects): the
// imbalance (slowest over mean) of the brick render times, fragments and voxels, and the
// compositing figures.
Json dataParallelSummary(const Json& ranks);

// The data-parallel frames of one network: sets every FragmentCollector's clip box to this
// rank's brick, renders up to the HybridCompositors (their background made transparent),
// composites their images across the ranks, applies each compositor's background once, and on
// rank 0 hands the result to the processors after the compositor (legend, writers), which run
// only there. A supersampled capture (samples > 1) is composited per sub-sample (the
// compositors' setSubsampleOutput) and box filtered on rank 0 after compositing and after the
// background, as one process filters after its resolve. Throws UsageError for a workspace it
// cannot split exactly (a depth-complexity or deep output read downstream, a collector with
// its own clip box, no HybridCompositor).
class DataParallelRun {
public:
    DataParallelRun(Network& network, const ExecutionPlan& plan, MpiJob* job,
                    const std::string& workspace);
    ~DataParallelRun();

    // One frame: what ran on this rank (on rank 0 the writers too).
    RunStatistics renderFrame();
    // This rank's figures over all frames: brick, work, times, bytes.
    Json statistics() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace strata::cli
