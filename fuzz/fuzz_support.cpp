#include "fuzz_support.h"

#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "core/logging.h"

namespace strata::fuzz {
namespace {

// Removes the scratch folder when the process exits normally; after a crash it stays behind
// (it holds the last input, which is useful then).
class ScratchDir {
public:
    ScratchDir()
        : path_(std::filesystem::temp_directory_path() /
                ("strata_fuzz_" + std::to_string(::getpid()))) {
        std::filesystem::create_directories(path_);
        Log::setSink([](const LogMessage&) {});
        // Strata's own limit on what a header may make it allocate (core/limits.h), well below
        // the fuzzers' memory limits (libFuzzer -malloc_limit_mb, the replay driver's address
        // space), so that a claimed size Strata checks is an Error here rather than an
        // out-of-memory finding; allocations that skip the check still meet those limits. A
        // value in the environment wins.
        ::setenv("STRATA_MAX_ALLOCATION", "256M", /*overwrite=*/0);
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;

    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

}  // namespace

const std::filesystem::path& scratchDir() {
    static const ScratchDir dir;
    return dir.path();
}

std::string writeInput(const std::uint8_t* data, std::size_t size, std::string_view extension) {
    const std::string path = (scratchDir() / ("input" + std::string(extension))).string();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out)
        fail("cannot write the input to '" + path + "'");
    return path;
}

namespace {
std::uint64_t accepted = 0;
std::string lastError;
}  // namespace

void expectedError(const Error& error) {
    static const bool verbose = std::getenv("STRATA_FUZZ_VERBOSE") != nullptr;
    lastError = error.what();
    if (verbose)
        std::fprintf(stderr, "fuzz: Error: %s\n", error.what());
}

void acceptedRead() {
    ++accepted;
}

std::uint64_t acceptedReads() {
    return accepted;
}

const std::string& lastExpectedError() {
    return lastError;
}

void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz: %s\n", what.c_str());
    std::fflush(stderr);
    std::abort();
}

}  // namespace strata::fuzz
