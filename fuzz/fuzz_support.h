#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/error.h"

// Shared by the fuzz targets (fuzz_*.cpp): each defines LLVMFuzzerTestOneInput and links either
// libFuzzer (STRATA_FUZZ, scripts/fuzz.sh) or the replay driver (replay_main.cpp, the ctest
// tests labelled fuzz).
namespace strata::fuzz {

// This process's scratch folder, /tmp/strata_fuzz_<pid>: created on first use, reused for every
// input, removed at exit. The first call also silences Strata's log (and with it VTK's
// messages, which Strata routes there), since warnings about bad input are expected by the
// thousand and printing them would slow the fuzzer down, and sets STRATA_MAX_ALLOCATION to 256M
// unless it is set.
const std::filesystem::path& scratchDir();

// Writes the input to scratchDir()/"input<extension>" (readers choose the format by extension)
// and returns the path.
std::string writeInput(const std::uint8_t* data, std::size_t size, std::string_view extension);

// An Error that bad input is expected to give: printed when STRATA_FUZZ_VERBOSE is set (how to
// check that the seeds are valid files), ignored otherwise.
void expectedError(const Error& error);

// Counts a read of the input that succeeded (readExpectingErrors does).
void acceptedRead();
// How many reads succeeded in this process, and the message of the last expected error: the
// replay driver checks with them that each seed, a valid file, is accepted (a reader that
// refused everything would otherwise pass).
std::uint64_t acceptedReads();
const std::string& lastExpectedError();

// Runs `read` on input that may be malformed: strata::Error is the expected outcome of bad
// input and goes to expectedError. Anything else (another exception, a crash, a sanitizer
// report, a hang) leaves this function and is a finding.
template <typename Read>
void readExpectingErrors(Read&& read) {
    try {
        read();
        acceptedRead();
    } catch (const Error& e) {
        expectedError(e);
    }
}

// Reports a broken invariant: prints "fuzz: <what>" and aborts, which libFuzzer and the replay
// driver both record as a crash with the input that caused it.
[[noreturn]] void fail(const std::string& what);

}  // namespace strata::fuzz
