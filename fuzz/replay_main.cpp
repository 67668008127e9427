// The replay driver of the fuzz targets: a main() that feeds files, and deterministic mutations
// of them, to the target's LLVMFuzzerTestOneInput.
//
// Hand-rolled on purpose: libFuzzer needs clang and libraries built with its coverage
// instrumentation (the STRATA_FUZZ build, scripts/fuzz.sh), which the ordinary g++ build does
// not have. This driver keeps every seed, every crash input once found (fuzz/regressions/) and a
// fixed set of mutations in the g++ test suite (ctest label fuzz), so a fixed finding stays fixed
// and the readers meet malformed input on every test run, in seconds.
//
//   fuzz_<parser> [--mutations N] [--timeout S] [--memory-mb M] [--mutate PATH]... [PATH]...
//   fuzz_<parser> --extract N --mutate FILE      writes mutation N of FILE to mutation-N-<name>
//
// PATH is a file or a folder (its regular files, sorted, not recursive; names starting with '.'
// are skipped). Each is run as it is; those given with --mutate are seeds, valid files that the
// target must accept (at least one of its reads succeeds), and are also run as N mutations
// (default 300): truncations, bit flips, byte insertions and deletions, repeated chunks and
// numbers replaced by extreme ones. The mutations come from a fixed-seed generator keyed by the
// file's name and the mutation's number, so every run, on every machine, tries the same inputs.
//
// A failure (crash, abort, escaping exception, sanitizer report, an input running longer than
// --timeout seconds, default 30) prints which input it was and writes it to
// replay-failure-<target> in the working folder (or in $STRATA_FUZZ_FAILURE_DIR), ready to be
// replayed alone or added to fuzz/regressions/<target>/. Inputs that take a second or more are
// named on stderr. Outside sanitizer builds the address space is limited to --memory-mb
// (default 2048, libFuzzer's default RSS limit), so a reader that trusts a size in a header
// fails with std::bad_alloc, as it would under libFuzzer's memory limits, instead of exhausting
// the machine or spending seconds filling gigabytes.

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#define STRATA_REPLAY_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define STRATA_REPLAY_SANITIZED 1
#endif
#endif
#ifdef STRATA_REPLAY_SANITIZED
#include <sanitizer/common_interface_defs.h>
#endif

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

// What the signal handlers need, prepared before each input: async-signal-safe code can only
// write() what already exists.
struct Current {
    bool active = false;  // between the start and the end of an input
    // The input running, or the one that ran last: heap corruption is often noticed only by a
    // later free, after its input has returned.
    std::vector<std::uint8_t> bytes;
    std::string description;  // "mutation 17 of seeds/nrrd/raw_float.nrrd"
    std::string failurePath;
};
// Never destroyed: LeakSanitizer's report at exit runs the death callback after static
// destructors, and it still needs the last input.
Current& current = *new Current;

void writeAll(int fd, const void* bytes, std::size_t size) {
    const char* p = static_cast<const char*>(bytes);
    while (size > 0) {
        const ssize_t n = ::write(fd, p, size);
        if (n <= 0)
            return;
        p += n;
        size -= static_cast<std::size_t>(n);
    }
}

void writeMessage(const char* text) {
    writeAll(STDERR_FILENO, text, std::strlen(text));
}

// Async-signal-safe: open, write, close.
void saveCurrentInput(const char* why) {
    writeMessage("\nreplay: ");
    writeMessage(why);
    if (current.description.empty()) {
        writeMessage(" before the first input\n");
        return;
    }
    writeMessage(current.active ? " on " : " after the last input, which was ");
    writeMessage(current.description.c_str());
    const int fd = ::open(current.failurePath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
        writeAll(fd, current.bytes.data(), current.bytes.size());
        ::close(fd);
        writeMessage("\nreplay: that input is saved as ");
        writeMessage(current.failurePath.c_str());
    }
    writeMessage("\n");
}

const char* signalName(int signal) {
    switch (signal) {
        case SIGALRM:
            return "timeout";
        case SIGABRT:
            return "abort";
        case SIGSEGV:
            return "segmentation fault";
        case SIGBUS:
            return "bus error";
        case SIGFPE:
            return "floating-point exception";
        case SIGILL:
            return "illegal instruction";
        default:
            return "signal";
    }
}

void onSignal(int signal) {
    saveCurrentInput(signalName(signal));
    // Die of the same signal, so ctest and the shell see what happened.
    ::signal(signal == SIGALRM ? SIGABRT : signal, SIG_DFL);
    ::raise(signal == SIGALRM ? SIGABRT : signal);
}

void installHandlers() {
    // Under a sanitizer the runtime reports crashes itself (with the stack) and then calls the
    // death callback; replacing its SIGSEGV handler would lose the report.
#ifdef STRATA_REPLAY_SANITIZED
    __sanitizer_set_death_callback([] { saveCurrentInput("sanitizer report"); });
    const int signals[] = {SIGABRT, SIGALRM};
#else
    const int signals[] = {SIGABRT, SIGALRM, SIGSEGV, SIGBUS, SIGFPE, SIGILL};
#endif
    for (int s : signals)
        ::signal(s, onSignal);
}

// SplitMix64: tiny, fixed and the same everywhere (std::uniform_int_distribution is not).
class Random {
public:
    explicit Random(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    // In [0, n); 0 when n is 0.
    std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }

private:
    std::uint64_t state_;
};

std::uint64_t fnv1a(std::string_view text) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : text)
        h = (h ^ c) * 0x100000001b3ull;
    return h;
}

// Bytes and numbers that readers tend to mishandle: separators, line ends, and counts and sizes
// at the edges of the integer types or beyond any sane allocation.
constexpr std::uint8_t kBytes[] = {0x00, 0xff, 0x7f, 0x80, '\n', '\r',
                                   ' ',  '-',  '9',  '"',  '{',  '['};
constexpr const char* kNumbers[] = {"0",           "-1",           "1",          "255",
                                    "65536",       "2147483647",   "2147483648", "4294967296",
                                    "99999999999", "-99999999999", "1e999",      "nan",
                                    "inf",         "1e-999"};

void mutateOnce(std::vector<std::uint8_t>& bytes, Random& random) {
    const std::size_t size = bytes.size();
    switch (random.below(7)) {
        case 0:  // truncate
            bytes.resize(random.below(size + 1));
            break;
        case 1:  // flip 1 to 4 bits
            if (size == 0)
                break;
            for (std::size_t n = 1 + random.below(4); n > 0; --n) {
                bytes[random.below(size)] ^= static_cast<std::uint8_t>(1u << random.below(8));
            }
            break;
        case 2: {  // insert 1 to 8 random or separator bytes
            const std::size_t at = random.below(size + 1);
            const std::size_t n = 1 + random.below(8);
            std::vector<std::uint8_t> inserted(n);
            for (auto& b : inserted) {
                b = random.below(2) ? static_cast<std::uint8_t>(random.next())
                                    : kBytes[random.below(std::size(kBytes))];
            }
            bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), inserted.begin(),
                         inserted.end());
            break;
        }
        case 3: {  // delete 1 to 16 bytes
            if (size == 0)
                break;
            const std::size_t at = random.below(size);
            const std::size_t n = std::min(size - at, 1 + random.below(16));
            bytes.erase(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                        bytes.begin() + static_cast<std::ptrdiff_t>(at + n));
            break;
        }
        case 4: {  // replace a run of digits (the one at or after a random place) by an extreme
                   // number
            std::size_t at = random.below(size);
            while (at < size && !(bytes[at] >= '0' && bytes[at] <= '9'))
                ++at;
            if (at >= size)
                break;
            std::size_t end = at;
            while (end < size && ((bytes[end] >= '0' && bytes[end] <= '9') || bytes[end] == '.')) {
                ++end;
            }
            const std::string_view number = kNumbers[random.below(std::size(kNumbers))];
            bytes.erase(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                        bytes.begin() + static_cast<std::ptrdiff_t>(end));
            bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), number.begin(),
                         number.end());
            break;
        }
        case 5: {  // repeat a chunk of up to 64 bytes somewhere else
            if (size == 0)
                break;
            const std::size_t from = random.below(size);
            const std::size_t n = std::min(size - from, 1 + random.below(64));
            const std::vector<std::uint8_t> chunk(
                bytes.begin() + static_cast<std::ptrdiff_t>(from),
                bytes.begin() + static_cast<std::ptrdiff_t>(from + n));
            const std::size_t at = random.below(size + 1);
            bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), chunk.begin(),
                         chunk.end());
            break;
        }
        default:  // overwrite a byte with a separator or an edge value
            if (size == 0)
                break;
            bytes[random.below(size)] = kBytes[random.below(std::size(kBytes))];
            break;
    }
}

// One to three stacked mutations, keyed by the file name (not its path, so checkouts agree)
// and the mutation's number.
std::vector<std::uint8_t> mutate(const std::vector<std::uint8_t>& seed, const std::string& name,
                                 std::size_t index) {
    Random random(fnv1a(name) ^ (0x5851f42d4c957f2dull * (index + 1)));
    std::vector<std::uint8_t> bytes = seed;
    for (std::size_t n = 1 + random.below(3); n > 0; --n)
        mutateOnce(bytes, random);
    return bytes;
}

struct Options {
    std::optional<std::size_t> extract;
    std::size_t mutations = 300;
    unsigned timeoutSeconds = 30;
    std::size_t memoryMb = 2048;
    std::vector<std::pair<fs::path, bool>> paths;  // path, mutate
};

[[noreturn]] void usage(const char* program, const std::string& problem) {
    std::fprintf(stderr,
                 "%s: %s\nusage: %s [--mutations N] [--timeout S] [--memory-mb M] "
                 "[--mutate PATH]... [PATH]...\n       %s --extract N --mutate FILE\n",
                 program, problem.c_str(), program, program);
    std::exit(2);
}

Options parseOptions(int argc, char** argv) {
    Options options;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc)
                usage(argv[0], arg + " needs a value");
            return argv[++i];
        };
        auto number = [&](const std::string& text) -> std::size_t {
            char* end = nullptr;
            const unsigned long long n = std::strtoull(text.c_str(), &end, 10);
            if (text.empty() || *end != '\0')
                usage(argv[0], arg + ": expected a number");
            return static_cast<std::size_t>(n);
        };
        if (arg == "--mutations") {
            options.mutations = number(value());
        } else if (arg == "--timeout") {
            options.timeoutSeconds = static_cast<unsigned>(number(value()));
        } else if (arg == "--memory-mb") {
            options.memoryMb = number(value());
        } else if (arg == "--extract") {
            options.extract = number(value());
        } else if (arg == "--mutate") {
            options.paths.emplace_back(value(), true);
        } else if (arg.rfind("-", 0) == 0) {
            usage(argv[0], "unknown option " + arg);
        } else {
            options.paths.emplace_back(arg, false);
        }
    }
    if (options.paths.empty())
        usage(argv[0], "no input");
    return options;
}

std::vector<fs::path> filesIn(const fs::path& path, const char* program) {
    std::error_code ec;
    if (fs::is_regular_file(path, ec))
        return {path};
    if (!fs::is_directory(path, ec))
        usage(program, "'" + path.string() + "' does not exist");
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(path)) {
        if (entry.is_regular_file() && entry.path().filename().string().rfind(".", 0) != 0) {
            files.push_back(entry.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

std::vector<std::uint8_t> readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

int main(int argc, char** argv) {
    const Options options = parseOptions(argc, argv);
    const std::string target = fs::path(argv[0]).filename().string();
    const char* failureDir = std::getenv("STRATA_FUZZ_FAILURE_DIR");
    current.failurePath =
        ((failureDir ? fs::path(failureDir) : fs::current_path()) / ("replay-failure-" + target))
            .string();
#ifndef STRATA_REPLAY_SANITIZED
    if (options.memoryMb > 0) {
        const rlim_t bytes = static_cast<rlim_t>(options.memoryMb) << 20;
        const rlimit limit{bytes, bytes};
        ::setrlimit(RLIMIT_AS, &limit);
    }
#endif
    installHandlers();

    const auto start = std::chrono::steady_clock::now();
    std::size_t files = 0, runs = 0, mutated = 0;
    auto run = [&](std::vector<std::uint8_t> bytes, std::string description) {
        current.description = std::move(description);
        current.bytes = std::move(bytes);
        current.active = true;
        ::alarm(options.timeoutSeconds);
        const auto inputStart = std::chrono::steady_clock::now();
        LLVMFuzzerTestOneInput(current.bytes.data(), current.bytes.size());
        const double inputSeconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - inputStart).count();
        ::alarm(0);
        current.active = false;
        if (inputSeconds >= 1.0) {
            std::fprintf(stderr, "replay: slow input, %.1f s: %s\n", inputSeconds,
                         current.description.c_str());
        }
        ++runs;
    };
    std::size_t refusedSeeds = 0;
    for (const auto& [path, mutateIt] : options.paths) {
        if (options.extract && !mutateIt)
            continue;
        for (const fs::path& file : filesIn(path, argv[0])) {
            const std::vector<std::uint8_t> seed = readBytes(file);
            ++files;
            const std::uint64_t acceptedBefore = strata::fuzz::acceptedReads();
            run(seed, file.string());
            if (!mutateIt)
                continue;
            if (strata::fuzz::acceptedReads() == acceptedBefore && !options.extract) {
                std::fprintf(stderr, "replay: the seed %s, a valid file, was refused: %s\n",
                             file.string().c_str(), strata::fuzz::lastExpectedError().c_str());
                ++refusedSeeds;
            }
            const std::string name = file.filename().string();
            ++mutated;
            if (options.extract) {
                const std::string out = "mutation-" + std::to_string(*options.extract) + "-" + name;
                const auto bytes = mutate(seed, name, *options.extract);
                std::ofstream(out, std::ios::binary)
                    .write(reinterpret_cast<const char*>(bytes.data()),
                           static_cast<std::streamsize>(bytes.size()));
                std::printf("%s: wrote %s (%zu bytes)\n", target.c_str(), out.c_str(),
                            bytes.size());
                continue;
            }
            for (std::size_t i = 0; i < options.mutations; ++i) {
                run(mutate(seed, name, i),
                    "mutation " + std::to_string(i) + " of " + file.string());
            }
        }
    }
    if (options.extract)
        return 0;
    if (refusedSeeds > 0) {
        std::fprintf(stderr, "%s: %zu seed(s) refused\n", target.c_str(), refusedSeeds);
        return 1;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "%s: %zu files (%zu of them mutated %zu times each), %zu runs in %.1f s, no failure\n",
        target.c_str(), files, mutated, options.mutations, runs, seconds);
    return 0;
}
