#include "output_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <regex>
#include <set>

#include "error.h"
#include "network.h"

namespace strata {
namespace fs = std::filesystem;

namespace {

// ---- Temporary files removed on signals --------------------------------------------------
// The handler may only make async-signal-safe calls, so the paths live in fixed slots that it
// reads without locks: a slot holds a pointer to a path that stays alive while it is published.

constexpr std::size_t kSlots = 64;
std::array<std::atomic<const char*>, kSlots> temporarySlots{};
struct sigaction previousActions[NSIG];
constexpr std::array<int, 4> kCleanedSignals = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

extern "C" void removeTemporariesOnSignal(int signal) {
    for (auto& slot : temporarySlots) {
        if (const char* path = slot.load())
            ::unlink(path);
    }
    // Then whatever would have happened without us: the previous handler, or the default
    // action (usually termination) with the signal re-raised so the exit status tells it.
    const struct sigaction& previous = previousActions[signal];
    if (!(previous.sa_flags & SA_SIGINFO) && previous.sa_handler != SIG_DFL &&
        previous.sa_handler != SIG_IGN) {
        previous.sa_handler(signal);
        return;
    }
    ::signal(signal, SIG_DFL);
    ::raise(signal);
}

void installSignalCleanup() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (int s : kCleanedSignals) {
            struct sigaction action {};
            action.sa_handler = removeTemporariesOnSignal;
            sigemptyset(&action.sa_mask);
            struct sigaction previous {};
            if (::sigaction(s, nullptr, &previous) != 0)
                continue;
            if (previous.sa_handler == SIG_IGN)
                continue;  // the caller chose to ignore it
            previousActions[s] = previous;
            ::sigaction(s, &action, nullptr);
        }
    });
}

// Publishes a temporary path for the signal handler while it exists.
class TemporaryRegistration {
public:
    explicit TemporaryRegistration(const std::string& path) : path_(path) {
        installSignalCleanup();
        for (auto& slot : temporarySlots) {
            const char* expected = nullptr;
            if (slot.compare_exchange_strong(expected, path_.c_str())) {
                slot_ = &slot;
                return;
            }
        }
        // More than kSlots writes at once: this one is still removed on errors, only not on a
        // signal.
    }
    ~TemporaryRegistration() {
        if (slot_)
            slot_->store(nullptr);
    }
    TemporaryRegistration(const TemporaryRegistration&) = delete;
    TemporaryRegistration& operator=(const TemporaryRegistration&) = delete;

private:
    std::string path_;
    std::atomic<const char*>* slot_ = nullptr;
};

// ---- Temporary names ---------------------------------------------------------------------

// Short names, whatever the target's length: ".strata-<pid>-<n>.tmp".
const std::regex& temporaryPattern() {
    static const std::regex pattern(R"(\.strata-(\d+)-\d+\.tmp)");
    return pattern;
}

std::string temporaryName() {
    static std::atomic<unsigned> counter{0};
    return ".strata-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".tmp";
}

// Removes temporary files of processes that no longer exist, once per folder and process.
void removeStaleTemporaries(const fs::path& directory) {
    static std::mutex mutex;
    static std::set<std::string> cleaned;
    {
        std::lock_guard lock(mutex);
        if (!cleaned.insert(directory.string()).second)
            return;
    }
    std::error_code ec;
    for (fs::directory_iterator it(directory, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        std::smatch match;
        if (!std::regex_match(name, match, temporaryPattern()))
            continue;
        const long pid = std::stol(match[1]);
        if (pid == ::getpid())
            continue;
        if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) {
            std::error_code ignored;
            fs::remove(it->path(), ignored);
        }
    }
}

// ---- Writing -----------------------------------------------------------------------------

[[noreturn]] void fail(const fs::path& target, const std::string& reason) {
    throw Error("cannot write '" + target.string() + "': " + reason);
}

std::string systemReason(int error) {
    return std::strerror(error);
}

// Every byte or an error; EINTR and short writes are retried.
void writeAll(int fd, std::string_view bytes, const fs::path& target) {
    const char* data = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, data, left);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            fail(target, systemReason(errno));
        }
        if (n == 0)
            fail(target, "the system accepted no bytes");
        data += n;
        left -= static_cast<std::size_t>(n);
    }
}

void writeSpecial(const fs::path& target, std::string_view bytes, bool fifo) {
    // O_NONBLOCK first: opening a FIFO that nobody reads fails with ENXIO instead of blocking.
    const int fd =
        ::open(target.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY | (fifo ? O_NONBLOCK : 0));
    if (fd < 0) {
        if (fifo && errno == ENXIO)
            fail(target, "it is a FIFO that no process is reading");
        fail(target, systemReason(errno));
    }
    if (fifo) {
        const int flags = ::fcntl(fd, F_GETFL);
        ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    }
    try {
        writeAll(fd, bytes, target);
    } catch (...) {
        ::close(fd);
        throw;
    }
    if (::close(fd) != 0 && errno != EINTR)
        fail(target, systemReason(errno));
}

void writeRegular(const fs::path& target, std::string_view bytes) {
    const fs::path directory = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    struct stat folder {};
    if (::stat(directory.c_str(), &folder) != 0) {
        if (errno == ENOENT)
            fail(target, "folder '" + directory.string() + "' does not exist");
        fail(target, "folder '" + directory.string() + "': " + systemReason(errno));
    }
    if (!S_ISDIR(folder.st_mode))
        fail(target, "'" + directory.string() + "' is not a folder");
    removeStaleTemporaries(directory);

    const fs::path temporary = directory / temporaryName();
    const TemporaryRegistration registration(temporary.string());
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0)
        fail(target, systemReason(errno));
    auto removeTemporary = [&] { ::unlink(temporary.c_str()); };
    try {
        writeAll(fd, bytes, target);
        // The data must be on disk before the rename makes it the target, or a crash could
        // leave an empty file under the target's name.
        if (::fsync(fd) != 0)
            fail(target, systemReason(errno));
    } catch (...) {
        ::close(fd);
        removeTemporary();
        throw;
    }
    if (::close(fd) != 0) {
        const int error = errno;
        removeTemporary();
        fail(target, systemReason(error));
    }
    if (::rename(temporary.c_str(), target.c_str()) != 0) {
        const int error = errno;
        removeTemporary();
        fail(target, systemReason(error));
    }
    // The rename itself is durable once the folder is synced; not every file system supports
    // that, and the file is complete either way, so a failure here is not an error.
    const int dirFd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dirFd >= 0) {
        ::fsync(dirFd);
        ::close(dirFd);
    }
}

bool isWithin(const fs::path& path, const fs::path& folder) {
    auto p = path.begin();
    for (auto f = folder.begin(); f != folder.end(); ++f, ++p) {
        if (f->empty())
            continue;  // a trailing separator
        if (p == path.end() || *p != *f)
            return false;
    }
    return true;
}

// Absolute and with every symbolic link of the existing part resolved, so a link cannot lead a
// name out of its folder.
fs::path resolvedPath(const fs::path& path) {
    std::error_code ec;
    fs::path resolved = fs::weakly_canonical(fs::absolute(path), ec);
    return ec ? fs::absolute(path).lexically_normal() : resolved;
}

}  // namespace

void writeOutputFile(const fs::path& target, std::string_view bytes) {
    if (target.empty())
        throw Error("cannot write a file with an empty name");
    struct stat info {};
    if (::lstat(target.c_str(), &info) == 0) {
        if (S_ISLNK(info.st_mode)) {
            // Follow the link and write what it points to; a dangling link is written through.
            std::error_code ec;
            const fs::path pointed = fs::weakly_canonical(target, ec);
            if (ec)
                fail(target, ec.message());
            if (pointed != target) {
                writeOutputFile(pointed, bytes);
                return;
            }
        }
        if (::stat(target.c_str(), &info) == 0) {
            if (S_ISCHR(info.st_mode) || S_ISFIFO(info.st_mode)) {
                writeSpecial(target, bytes, S_ISFIFO(info.st_mode));
                return;
            }
            if (S_ISDIR(info.st_mode))
                fail(target, "it is a folder");
            if (!S_ISREG(info.st_mode)) {
                fail(target, "it is not a regular file, a character device or a FIFO");
            }
        }
    } else if (errno != ENOENT) {
        fail(target, systemReason(errno));
    }
    writeRegular(target, bytes);
}

void createFoldersFor(const fs::path& target, const std::string& who) {
    const fs::path folder = target.parent_path();
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec)
        throw Error(who + ": cannot create folder '" + folder.string() + "': " + ec.message());
}

OutputPlaces::OutputPlaces() : directory_("out") {}

const OutputPlaces& OutputPlaces::of(const Network* network) {
    static const OutputPlaces defaults;
    return network ? network->outputPlaces() : defaults;
}

void OutputPlaces::setDirectory(fs::path directory) {
    if (directory.empty())
        throw Error("the output folder cannot be an empty name");
    directory_ = std::move(directory);
}

void OutputPlaces::allow(fs::path directory) {
    if (directory.empty())
        throw Error("a folder to write into cannot be an empty name");
    allowed_.push_back(std::move(directory));
}

fs::path OutputPlaces::resolve(const std::string& name, const std::string& who) const {
    if (name.empty())
        throw Error(who + ": the file name is empty");
    const fs::path base = resolvedPath(directory_);
    const fs::path target =
        resolvedPath(fs::path(name).is_absolute() ? fs::path(name) : directory_ / name);
    if (isWithin(target, base))
        return target;
    for (const fs::path& folder : allowed_) {
        if (isWithin(target, resolvedPath(folder)))
            return target;
    }
    std::string message =
        who + ": '" + name + "' is outside the output folder '" + directory_.string() + "'";
    if (!allowed_.empty()) {
        message += " and the folders allowed with --allow-write";
    }
    throw Error(message +
                " (writers may only write inside it; name another folder with "
                "--output or --allow-write)");
}

}  // namespace strata
