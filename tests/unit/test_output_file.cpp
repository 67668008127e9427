// writeOutputFile and OutputPlaces: every file Strata writes goes through them (issue 17).
// Full disks (a small tmpfs, when the tests run as root), FIFOs, devices, folders, symbolic
// links, signals during a write and temporary files of a dead process.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/output_file.h"

namespace {

namespace fs = std::filesystem;
using strata::Error;
using strata::OutputPlaces;
using strata::writeOutputFile;

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Files in `dir` whose names start with ".strata-" (the writer's temporaries).
int temporaries(const fs::path& dir) {
    int n = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.path().filename().string().rfind(".strata-", 0) == 0)
            ++n;
    }
    return n;
}

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

class OutputFileTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("strata_output_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override {
        ::umount(dir_.c_str());
        fs::remove_all(dir_);
    }
    fs::path dir_;
};

TEST_F(OutputFileTest, WritesAndReplacesWholeFiles) {
    const fs::path target = dir_ / "a.txt";
    writeOutputFile(target, "first");
    EXPECT_EQ(readFile(target), "first");
    writeOutputFile(target, "second, longer");
    EXPECT_EQ(readFile(target), "second, longer");
    writeOutputFile(target, "");
    EXPECT_EQ(readFile(target), "");
    EXPECT_EQ(temporaries(dir_), 0);
}

TEST_F(OutputFileTest, MissingFolderNamesIt) {
    const std::string message = errorOf([&] { writeOutputFile(dir_ / "no" / "a.txt", "x"); });
    EXPECT_NE(message.find("cannot write '" + (dir_ / "no" / "a.txt").string() + "'"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("folder '" + (dir_ / "no").string() + "' does not exist"),
              std::string::npos)
        << message;
}

TEST_F(OutputFileTest, EmptyNameIsRefused) {
    EXPECT_NE(errorOf([] { writeOutputFile("", "x"); }).find("empty name"), std::string::npos);
}

TEST_F(OutputFileTest, FolderTargetIsRefusedAndKept) {
    fs::create_directories(dir_ / "folder");
    const std::string message = errorOf([&] { writeOutputFile(dir_ / "folder", "x"); });
    EXPECT_NE(message.find("it is a folder"), std::string::npos) << message;
    EXPECT_TRUE(fs::is_directory(dir_ / "folder"));
    EXPECT_EQ(temporaries(dir_), 0);
}

TEST_F(OutputFileTest, CharacterDeviceIsWrittenNotReplaced) {
    // /dev/null is the device every system has; it must still be a device afterwards.
    writeOutputFile("/dev/null", "discarded");
    struct stat info {};
    ASSERT_EQ(::stat("/dev/null", &info), 0);
    EXPECT_TRUE(S_ISCHR(info.st_mode));
}

TEST_F(OutputFileTest, FifoIsWrittenDirectlyToItsReader) {
    const fs::path fifo = dir_ / "pipe";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // The read end is open before the write (a non-blocking open needs no writer), so the
    // writer finds its reader at once: an order of events, not a wait. The text fits the pipe's
    // buffer, so it is read back after the writer closed, up to the end of file.
    const int readEnd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
    ASSERT_GE(readEnd, 0);
    const std::string message = errorOf([&] { writeOutputFile(fifo, "through the pipe"); });
    ASSERT_EQ(::fcntl(readEnd, F_SETFL, ::fcntl(readEnd, F_GETFL) & ~O_NONBLOCK), 0);
    std::string received;
    char buffer[256];
    for (ssize_t n; (n = ::read(readEnd, buffer, sizeof(buffer))) > 0;)
        received.append(buffer, static_cast<std::size_t>(n));
    ::close(readEnd);
    EXPECT_EQ(message, "");
    EXPECT_EQ(received, "through the pipe");
    struct stat info {};
    ASSERT_EQ(::stat(fifo.c_str(), &info), 0);
    EXPECT_TRUE(S_ISFIFO(info.st_mode)) << "the FIFO was replaced";
}

TEST_F(OutputFileTest, FifoWithoutReaderFailsInsteadOfBlocking) {
    const fs::path fifo = dir_ / "pipe";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const std::string message = errorOf([&] { writeOutputFile(fifo, "nobody listens"); });
    EXPECT_NE(message.find("a FIFO that no process is reading"), std::string::npos) << message;
    struct stat info {};
    ASSERT_EQ(::stat(fifo.c_str(), &info), 0);
    EXPECT_TRUE(S_ISFIFO(info.st_mode));
}

TEST_F(OutputFileTest, SymbolicLinkIsFollowedAndKept) {
    writeOutputFile(dir_ / "real.txt", "old");
    fs::create_symlink(dir_ / "real.txt", dir_ / "link.txt");
    writeOutputFile(dir_ / "link.txt", "new");
    EXPECT_TRUE(fs::is_symlink(dir_ / "link.txt"));
    EXPECT_EQ(readFile(dir_ / "real.txt"), "new");
}

TEST_F(OutputFileTest, LongTargetNamesStillFit) {
    // 250 characters: the temporary name must not grow with the target's (255-byte limit).
    const fs::path target = dir_ / (std::string(246, 'a') + ".png");
    writeOutputFile(target, "x");
    EXPECT_EQ(readFile(target), "x");
}

TEST_F(OutputFileTest, StaleTemporaryOfADeadProcessIsRemoved) {
    // A child that exits at once gives a process id that is certainly not running.
    const pid_t child = ::fork();
    if (child == 0)
        ::_exit(0);
    ASSERT_GT(child, 0);
    ::waitpid(child, nullptr, 0);
    const fs::path stale = dir_ / (".strata-" + std::to_string(child) + "-0.tmp");
    std::ofstream(stale) << "left by a dead run";
    const fs::path ours = dir_ / (".strata-" + std::to_string(::getppid()) + "-7.tmp");
    std::ofstream(ours) << "a live process's temporary";
    writeOutputFile(dir_ / "a.txt", "x");
    EXPECT_FALSE(fs::exists(stale));
    EXPECT_TRUE(fs::exists(ours)) << "a temporary of a live process was removed";
}

TEST_F(OutputFileTest, SignalDuringWriteRemovesTheTemporary) {
    for (int signal : {SIGTERM, SIGINT}) {
        const fs::path target = dir_ / "big.bin";
        const pid_t child = ::fork();
        if (child == 0) {
            // Large enough that the write (and its fsync) is still running when the signal
            // arrives; the parent signals as soon as the temporary file appears.
            const std::string bytes(std::size_t(768) << 20, 'x');
            writeOutputFile(target, bytes);
            ::_exit(0);
        }
        ASSERT_GT(child, 0);
        const auto start = std::chrono::steady_clock::now();
        while (temporaries(dir_) == 0 &&
               std::chrono::steady_clock::now() - start < std::chrono::seconds(30)) {
            std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
        ::kill(child, signal);
        int status = 0;
        ::waitpid(child, &status, 0);
        if (WIFEXITED(status)) {
            GTEST_SKIP() << "the write finished before the signal arrived";
        }
        ASSERT_TRUE(WIFSIGNALED(status));
        EXPECT_EQ(WTERMSIG(status), signal) << "the signal's usual action must still happen";
        EXPECT_EQ(temporaries(dir_), 0) << "signal " << signal << " left a temporary file";
        EXPECT_FALSE(fs::exists(target));
    }
}

TEST_F(OutputFileTest, FullDiskFailsAndKeepsThePreviousFile) {
    if (::geteuid() != 0)
        GTEST_SKIP() << "mounting a small tmpfs needs root";
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=64k") != 0) {
        GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
    }
    const fs::path target = dir_ / "image.png";
    writeOutputFile(target, "the previous image");
    const std::string message =
        errorOf([&] { writeOutputFile(target, std::string(200 * 1024, 'x')); });
    EXPECT_EQ(message, "cannot write '" + target.string() + "': No space left on device");
    EXPECT_TRUE(readFile(target) == "the previous image") << "the previous file was replaced";
    EXPECT_EQ(temporaries(dir_), 0);
}

// ---- OutputPlaces --------------------------------------------------------------------------

TEST_F(OutputFileTest, PlacesResolveInsideTheOutputFolder) {
    OutputPlaces places;
    places.setDirectory(dir_ / "out");
    EXPECT_EQ(places.resolve("a.png", "w"), fs::weakly_canonical(dir_ / "out" / "a.png"));
    EXPECT_EQ(places.resolve("sub/../b.png", "w"), fs::weakly_canonical(dir_ / "out" / "b.png"));
    EXPECT_EQ(places.resolve((dir_ / "out" / "c.png").string(), "w"),
              fs::weakly_canonical(dir_ / "out" / "c.png"));
}

TEST_F(OutputFileTest, PlacesRefuseNamesOutside) {
    OutputPlaces places;
    places.setDirectory(dir_ / "out");
    fs::create_directories(dir_ / "out");
    for (const std::string& name :
         {std::string("/tmp/abs.stl"), std::string("../outside/rel.stl"),
          std::string("../../../../../../deep.ply"), std::string("../out2/x.stl")}) {
        const std::string message =
            errorOf([&] { places.resolve(name, "MeshWriter 'save': file"); });
        EXPECT_EQ(message, "MeshWriter 'save': file: '" + name +
                               "' is outside the output folder '" + (dir_ / "out").string() +
                               "' (writers may only write inside it; name another folder with "
                               "--output or --allow-write)")
            << name;
    }
}

TEST_F(OutputFileTest, PlacesRefuseASymbolicLinkOut) {
    fs::create_directories(dir_ / "out");
    fs::create_directories(dir_ / "elsewhere");
    fs::create_directory_symlink(dir_ / "elsewhere", dir_ / "out" / "escape");
    OutputPlaces places;
    places.setDirectory(dir_ / "out");
    EXPECT_NE(errorOf([&] { places.resolve("escape/x.png", "w"); }).find("is outside"),
              std::string::npos);
}

TEST_F(OutputFileTest, PlacesAcceptAllowedFolders) {
    OutputPlaces places;
    places.setDirectory(dir_ / "out");
    places.allow(dir_ / "meshes");
    EXPECT_EQ(places.resolve((dir_ / "meshes" / "m.vtp").string(), "w"),
              fs::weakly_canonical(dir_ / "meshes" / "m.vtp"));
    EXPECT_EQ(places.resolve("../meshes/m.vtp", "w"),
              fs::weakly_canonical(dir_ / "meshes" / "m.vtp"));
    EXPECT_NE(errorOf([&] {
                  places.resolve("../other/m.vtp", "w");
              }).find("and the folders allowed with --allow-write"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { places.setDirectory(""); }).find("empty"), std::string::npos);
}

}  // namespace
