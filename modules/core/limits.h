#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/error.h"

namespace strata {

// Limits on what a file may make Strata allocate. A reader computes the size a file's header
// claims in 64 bits (SizeClaim), compares it with what the file really holds where the format
// allows, and with allocationLimitBytes() before it allocates anything, so that a hostile or
// corrupt header is a one-line Error naming the file and the size instead of std::bad_alloc.

// The most bytes one allocation for a file's data may take: the environment variable
// STRATA_MAX_ALLOCATION (a byte count, or with a binary suffix: 512K, 512M, 4G, 1T; "4GiB" and
// "4GB" mean the same), else a quarter of the physical memory. Read on every call, so a test
// can set it. Throws UsageError for a value that is not a byte count.
std::uint64_t allocationLimitBytes();

// "4096", "1.5K", "512M", "4G", "4GiB" (K, M, G, T are powers of 1024) as bytes; nullopt for
// anything else, for 0 and for sizes beyond 64 bits.
std::optional<std::uint64_t> parseByteCount(std::string_view text);

// `bytes`, lowered to the byte count in the environment variable `variable` when that is set and
// smaller (STRATA_BRICK_BUDGET, STRATA_TILE_BUDGET: for a smaller GPU than a workspace's author
// had); a value that is not a byte count is an Error "<who>: <variable> '<value>' is not a byte
// count (e.g. 512M, 4G)".
double lowerByEnvironment(double bytes, const char* variable, const std::string& who);

// "900 bytes", "1.5 KiB", "6.0 GiB": the allocation limit in messages.
std::string formatBytes(std::uint64_t bytes);

// "96", "999999", "4e15", "4.8e10": a claimed count in messages (exact below a million).
std::string formatCount(std::uint64_t count);

// This process's resident memory now (/proc/self/statm) and its peak so far (getrusage), in
// bytes; 0 where the system does not say. For the statistics: what a frame, a processor and a
// rank hold.
std::uint64_t residentBytes();
std::uint64_t peakResidentBytes();
// Gives the heap's free pages back to the system (glibc's malloc_trim; nothing elsewhere).
void releaseFreedMemory();

// a * b and a + b, or nullopt when the result does not fit in 64 bits.
std::optional<std::uint64_t> checkedMultiply(std::uint64_t a, std::uint64_t b);
std::optional<std::uint64_t> checkedAdd(std::uint64_t a, std::uint64_t b);

// A size a file claims: the product of its factors, exact in 64 bits or marked as overflowing,
// with the text of how it was reached, for messages:
//   SizeClaim().times(100000).times(100000).times(100000, "voxels").times(4, "bytes")
// is 4e15 with the text "100000 x 100000 x 100000 voxels x 4 bytes".
class SizeClaim {
public:
    // Multiplies by `factor`; `unit`, when given, follows it in the text.
    SizeClaim& times(std::uint64_t factor, std::string_view unit = {});

    bool overflows() const { return overflow_; }
    // The product; only meaningful when !overflows().
    std::uint64_t value() const { return value_; }
    // "100000 x 100000 x 100000 voxels x 4 bytes"
    const std::string& text() const { return text_; }
    // "100000 x 100000 x 100000 voxels x 4 bytes = 4e15 bytes", or with "= more than 2^64
    // bytes" when it overflows; `unit` names what the product counts.
    std::string describe(std::string_view unit = "bytes") const;

private:
    std::uint64_t value_ = 1;
    bool overflow_ = false;
    std::string text_;
};

// Why `claim` (in bytes) cannot be allocated, or nullopt when it can:
//   "header claims 100000 x 100000 x 100000 voxels x 4 bytes = 4e15 bytes, more than the
//    allocation limit of 6.0 GiB; set STRATA_MAX_ALLOCATION to raise it"
//   "header claims 1048576 x 1048576 x 1048576 x 4 values x 8 bytes, which overflows 64 bits"
std::optional<std::string> allocationProblem(const SizeClaim& claim);

// Throws context.fail(allocationProblem(claim)) when the claim is too large. `Context` is a
// reader's file context (FileSource, VolumeFileContext: anything with fail(what) returning an
// Error "<who>: '<path>': <what>").
template <typename Context>
void checkAllocation(const SizeClaim& claim, const Context& context) {
    if (auto problem = allocationProblem(claim)) {
        throw context.fail(*problem);
    }
}

// The same for a size without factors: "<what> = 8.0 GiB, more than the allocation limit ...".
template <typename Context>
void checkAllocation(std::uint64_t bytes, std::string_view what, const Context& context) {
    const std::uint64_t limit = allocationLimitBytes();
    if (bytes > limit) {
        throw context.fail(std::string(what) + " = " + formatCount(bytes) +
                           " bytes, more than the allocation limit of " + formatBytes(limit) +
                           "; set STRATA_MAX_ALLOCATION to raise it");
    }
}

}  // namespace strata
