#include "movie.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "commands.h"
#include "core/error.h"
#include "core/strings.h"

extern char** environ;

namespace strata::cli {
namespace {

namespace fs = std::filesystem;

std::string lastLine(const std::string& text) {
    std::string line, last;
    for (char c : text) {
        if (c == '\n' || c == '\r') {
            if (line.find_first_not_of(" \t") != std::string::npos)
                last = line;
            line.clear();
        } else {
            line += c;
        }
    }
    if (line.find_first_not_of(" \t") != std::string::npos)
        last = line;
    return last;
}

// Runs argv[0] with the arguments, its stdout and stderr into `output`; returns the exit
// status, or -signal.
int runProgram(const std::vector<std::string>& args, std::string& output) {
    int pipeEnds[2];
    if (::pipe(pipeEnds) != 0)
        throw Error(std::string("--movie: cannot create a pipe: ") + std::strerror(errno));
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, pipeEnds[1], 1);
    posix_spawn_file_actions_adddup2(&actions, pipeEnds[1], 2);
    posix_spawn_file_actions_addclose(&actions, pipeEnds[0]);
    std::vector<char*> argv;
    for (const auto& a : args)
        argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int spawned = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(pipeEnds[1]);
    if (spawned != 0) {
        ::close(pipeEnds[0]);
        throw Error("--movie: cannot run '" + args[0] + "': " + std::strerror(spawned));
    }
    char buffer[4096];
    ssize_t n = 0;
    while ((n = ::read(pipeEnds[0], buffer, sizeof buffer)) != 0) {
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            break;
        output.append(buffer, static_cast<std::size_t>(n));
    }
    ::close(pipeEnds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(status))
        return WEXITSTATUS(status);
    return WIFSIGNALED(status) ? -WTERMSIG(status) : -1;
}

bool executable(const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

}  // namespace

void checkMovieOptions(const MovieOptions& options) {
    if (options.file.empty())
        return;
    std::string ext = fs::path(options.file).extension().string();
    for (char& c : ext)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".mp4")
        throw UsageError("--movie '" + options.file + "': the movie must be an .mp4 file");
    if (!(options.framesPerSecond >= 1.0 && options.framesPerSecond <= 240.0))
        throw UsageError("--fps " + formatNumber(options.framesPerSecond) +
                         ": the frame rate must be 1 to 240");
    if (options.quality < 0 || options.quality > 51)
        throw UsageError("--quality " + std::to_string(options.quality) +
                         ": the quality (H.264 CRF) must be 0 (lossless) to 51");
}

std::string findFfmpeg() {
    if (const char* env = std::getenv("STRATA_FFMPEG"); env && *env) {
        if (!executable(env))
            throw Error(std::string("--movie: STRATA_FFMPEG '") + env +
                        "' is not an executable file");
        return env;
    }
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/bin:/bin";
    std::size_t start = 0;
    while (start <= dirs.size()) {
        const std::size_t end = std::min(dirs.find(':', start), dirs.size());
        const fs::path candidate = fs::path(dirs.substr(start, end - start)) / "ffmpeg";
        if (end > start && executable(candidate))
            return candidate.string();
        start = end + 1;
    }
    throw Error(
        "--movie: ffmpeg not found (install Debian's ffmpeg package, or set "
        "STRATA_FFMPEG)");
}

void encodeMovie(const std::vector<fs::path>& frames, const MovieOptions& options) {
    const std::string ffmpeg = findFfmpeg();
    const fs::path target(options.file);
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw Error("--movie '" + options.file + "': the folder '" + folder.string() +
                    "' does not exist");
    // A counter far above the output writer's, so that the two never pick the same name.
    static int counter = 1000000;
    const fs::path temporary = folder / (".strata-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(counter++) + ".tmp");
    // The frames as 000000.png, 000001.png ... (links in a folder of this process), so that
    // ffmpeg's image sequence reads them in order whatever the writer called them.
    const fs::path links = folder / (".strata-movie-" + std::to_string(::getpid()));
    struct Remove {
        fs::path file, folder;
        ~Remove() {
            std::error_code ignored;
            fs::remove(file, ignored);
            fs::remove_all(folder, ignored);
        }
    } cleanup{temporary, links};
    fs::create_directories(links, ec);
    if (ec)
        throw Error("--movie '" + options.file + "': cannot create '" + links.string() +
                    "': " + ec.message());
    for (std::size_t i = 0; i < frames.size(); ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "%06zu.png", i);
        fs::create_symlink(fs::absolute(frames[i]), links / name, ec);
        if (ec)
            throw Error("--movie '" + options.file + "': cannot link frame '" + frames[i].string() +
                        "': " + ec.message());
    }
    const std::vector<std::string> args = {ffmpeg,
                                           "-nostdin",
                                           "-hide_banner",
                                           "-loglevel",
                                           "error",
                                           "-y",
                                           "-framerate",
                                           formatNumber(options.framesPerSecond),
                                           "-start_number",
                                           "0",
                                           "-i",
                                           (links / "%06d.png").string(),
                                           "-vf",
                                           "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                           "-c:v",
                                           "libx264",
                                           "-crf",
                                           std::to_string(options.quality),
                                           "-pix_fmt",
                                           "yuv420p",
                                           "-movflags",
                                           "+faststart",
                                           "-f",
                                           "mp4",
                                           temporary.string()};
    std::string output;
    const int status = runProgram(args, output);
    if (status != 0) {
        const std::string why = lastLine(output);
        throw Error("--movie '" + options.file + "': ffmpeg failed (" +
                    (status > 0 ? "exit status " + std::to_string(status)
                                : "killed by signal " + std::to_string(-status)) +
                    ")" + (why.empty() ? std::string() : ": " + why));
    }
    if (!fs::is_regular_file(temporary, ec) || fs::file_size(temporary, ec) == 0)
        throw Error("--movie '" + options.file + "': ffmpeg wrote nothing");
    fs::rename(temporary, target, ec);
    if (ec)
        throw Error("cannot write '" + options.file + "': " + ec.message());
}

int renderMovie(const RunOptions& options, const std::function<int(const RunOptions&)>& render) {
    const MovieOptions& movie = options.movie;
    checkMovieOptions(movie);
    if (options.orbit == 0 && options.path.empty())
        throw UsageError("--movie '" + movie.file + "' needs --orbit or --path");
    if (!options.sweeps.empty())
        throw UsageError("--movie cannot be combined with --sweep");
    findFfmpeg();
    std::vector<std::pair<std::string, std::string>> written;
    RunOptions withList = options;
    withList.written = &written;
    std::string writer;
    std::vector<fs::path> frames;
    struct RemoveFrames {
        const std::vector<std::pair<std::string, std::string>>& written;
        const std::string& writer;
        bool keep;
        ~RemoveFrames() {
            if (keep)
                return;
            std::error_code ignored;
            for (const auto& [id, file] : written) {
                if (id == writer || writer.empty())
                    fs::remove(file, ignored);
            }
        }
    } removeFrames{written, writer, movie.keepFrames};
    const int code = render(withList);
    if (written.empty())
        throw Error("--movie '" + movie.file + "': the animation wrote no frames");
    writer = written.front().first;
    for (const auto& [id, file] : written) {
        if (id != writer)
            continue;
        if (fs::path(file).extension() != ".png")
            throw Error("--movie '" + movie.file + "': ImageWriter '" + writer + "' writes '" +
                        fs::path(file).extension().string() +
                        "' frames; a movie is made of PNG frames (set its format to png)");
        frames.push_back(file);
    }
    std::fprintf(stderr, "encoding %s: %zu frames at %s frames/s\n", movie.file.c_str(),
                 frames.size(), formatNumber(movie.framesPerSecond).c_str());
    encodeMovie(frames, movie);
    std::printf("wrote %s\n", movie.file.c_str());
    std::fflush(stdout);
    return code;
}

}  // namespace strata::cli
