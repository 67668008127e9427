#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace strata::cli {

struct RunOptions;

// How `strata run --movie` encodes its frames.
struct MovieOptions {
    std::string file;  // the .mp4 to write; empty: no movie
    double framesPerSecond = 25.0;
    int quality = 20;         // H.264 constant rate factor: 0 lossless .. 51 worst
    bool keepFrames = false;  // keep the PNG frames the movie is made of
};

// Throws UsageError for a movie name without the .mp4 extension, a frame rate outside
// [1, 240] or a quality outside [0, 51].
void checkMovieOptions(const MovieOptions& options);

// The ffmpeg program to run: $STRATA_FFMPEG, else `ffmpeg` on the PATH. Throws Error
// "--movie: ffmpeg not found (install Debian's ffmpeg package, or set STRATA_FFMPEG)".
std::string findFfmpeg();

// Encodes the PNG frames (in order, all of one size) as H.264 in an MP4 with ffmpeg (from
// links to the frames in ".strata-movie-<pid>", removed afterwards), written to a temporary
// file in the movie's folder (".strata-<pid>-<n>.tmp", the name the output writer's clean-up
// knows) and renamed over `options.file` only when ffmpeg succeeds; otherwise the
// temporary file is removed and the previous movie is untouched. Odd image sizes are padded by
// one pixel (yuv420p needs even ones). Throws Error "--movie '<file>': ffmpeg failed (exit
// status 1): <its last message>".
void encodeMovie(const std::vector<std::filesystem::path>& frames, const MovieOptions& options);

// `strata run --movie`: checks the options and finds ffmpeg before anything renders, runs
// `render` (the animation, with RunOptions::written set) and encodes the frames of the first
// ImageWriter that wrote any; the PNG frames are removed afterwards, also when rendering or
// encoding fails, unless --keep-frames. Usage errors: --movie without --orbit or --path, with
// --sweep. Returns render's exit code.
int renderMovie(const RunOptions& options, const std::function<int(const RunOptions&)>& render);

}  // namespace strata::cli
