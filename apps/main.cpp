// strata: the command line. run renders a workspace headless, view opens a window on it,
// edit serves the node editor in a browser, validate checks one, info lists the OpenGL context and
// every processor. --module FILE (and STRATA_MODULE_PATH) adds plugin modules' processors for every
// command. Exit codes: 0 success, 1 runtime error, 2 usage error, 130 interrupted (Ctrl-C).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "core/error.h"
#include "core/execution_plan.h"
#include "core/strings.h"
#include "editor/server.h"
#include "viewer.h"

int main(int argc, char** argv) {
    CLI::App app{"Strata: hybrid data rendering of transparent meshes, volumes and 3D LIC"};
    app.require_subcommand(1);
    app.set_version_flag("--version", STRATA_VERSION);
    // Before or after the command's name: every command sees the modules' processors.
    std::vector<std::string> modules;
    app.add_option("--module", modules,
                   "Load a plugin module (a .so file; repeatable), after those of "
                   "STRATA_MODULE_PATH");
    app.fallthrough();

    strata::cli::RunOptions runOptions;
    auto* run = app.add_subcommand("run", "Run a workspace headless and write its images");
    run->add_option("workspace", runOptions.workspace, "Workspace file (.json)")->required();
    run->add_option(
           "-o,--output", runOptions.outputDirectory,
           "Output folder: every writer writes inside it (ImageWriter: <folder>/<id>.<format>)")
        ->default_str("out");
    run->add_option("--allow-write", runOptions.writable,
                    "A further folder the workspace's writers may write into (repeatable)");
    run->add_option("--set", runOptions.assignments,
                    "Override a property: ID.PROPERTY=VALUE (VALUE as JSON, else a string)");
    run->add_option("--size", runOptions.size,
                    "Image size WIDTHxHEIGHT for every FragmentCollector");
    run->add_option("--stats", runOptions.statsFile, "Write run statistics as JSON to this file");
    run->add_option(
           "--orbit", runOptions.orbit,
           "Render N frames orbiting the camera about its target (files <id>_0000.png ...)")
        ->check(CLI::Range(1, 100000));
    run->add_option("--path", runOptions.path, "Render the workspace's camera path of this name");
    run->add_flag(
        "--interactive", runOptions.interactive,
        "Treat the --orbit/--path frames as camera motion (early fragment discarding applies)");
    run->add_flag("--fit", runOptions.fit,
                  "Turn every FragmentCollector's fit on: the camera keeps its direction and "
                  "frames all the meshes and volumes");
    run->add_option("--frames", runOptions.frames,
                    "Render only frames FIRST <= i < LAST (every STEP-th) of the --orbit/--path "
                    "animation: FIRST:LAST[:STEP]");
    run->add_option("--sweep", runOptions.sweeps,
                    "Render every value of a property, ID.PROPERTY=V1,V2,... (repeatable: their "
                    "product); files <id>[_<frame>]_ID.PROPERTY=V.png");
    run->add_option("--movie", runOptions.movie.file,
                    "Encode the --orbit/--path frames of the first ImageWriter as an H.264 "
                    "FILE.mp4 (with ffmpeg; the PNG frames are removed unless --keep-frames)");
    run->add_option("--fps", runOptions.movie.framesPerSecond, "Frame rate of --movie")
        ->default_str("25");
    run->add_option("--quality", runOptions.movie.quality,
                    "Quality of --movie: H.264 CRF, 0 (lossless) to 51 (worst)")
        ->default_str("20");
    run->add_flag("--keep-frames", runOptions.movie.keepFrames,
                  "Keep the PNG frames --movie is made of");
    run->add_option("--distribute", runOptions.distribute,
                    "Under mpirun: frames (each rank renders whole frames) or data (each rank "
                    "renders its brick of the scene in every frame; rank 0 writes the composite)")
        ->check(CLI::IsMember({"frames", "data"}))
        ->default_str("frames");
    run->add_option("--mpi-timeout", runOptions.mpiTimeout,
                    "Under mpirun: abort the job when no rank is heard from for this many seconds")
        ->default_str("600");

    std::string validateWorkspace;
    auto* validate = app.add_subcommand("validate", "Check a workspace without rendering it");
    validate->add_option("workspace", validateWorkspace, "Workspace file (.json)")->required();

    strata::cli::ViewOptions viewOptions;
    auto* view = app.add_subcommand("view", "Open a window on the workspace's compositor output");
    view->add_option("workspace", viewOptions.workspace, "Workspace file (.json)")->required();
    view->add_option("--size", viewOptions.size, "Window and image size WIDTHxHEIGHT");
    view->add_option(
        "--script", viewOptions.script,
        "Run a JSON list of steps (orbit, zoom, pan, key, screenshot, frames), then exit");
    view->add_flag("--hidden", viewOptions.hidden, "Do not show the window (with --script)");

    strata::editor::EditOptions editOptions;
    auto* edit = app.add_subcommand(
        "edit", "Edit a workspace in the browser: node graph, properties, live preview");
    edit->add_option("workspace", editOptions.workspace,
                     "Workspace file (.json); a new, empty one if it does not exist")
        ->required();
    edit->add_option("--port", editOptions.port, "Port to listen on (0: any free port)")
        ->default_str("8765");
    edit->add_option("--host", editOptions.host,
                     "Address to listen on (127.0.0.1: this machine only; reach a remote one "
                     "through an SSH tunnel)")
        ->default_str("127.0.0.1");
    bool noBrowser = false;
    edit->add_flag("--no-browser", noBrowser, "Print the URL without opening a browser");

    bool infoJson = false, infoMarkdown = false;
    auto* info = app.add_subcommand("info", "Show the OpenGL context and every processor");
    info->add_flag("--json", infoJson, "Machine-readable output");
    info->add_flag("--markdown", infoMarkdown,
                   "The processor reference as Markdown (docs/processors.md), without OpenGL");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "strata: usage error: %s (see strata --help)\n", e.what());
        return 2;
    }

    try {
        const strata::ProcessorFactory factory = strata::cli::makeFactory(modules);
        if (*run)
            return strata::cli::run(factory, runOptions);
        if (*validate)
            return strata::cli::validate(factory, validateWorkspace);
        if (*info)
            return infoMarkdown ? strata::cli::reference(factory)
                                : strata::cli::info(factory, infoJson);
        if (*view)
            return strata::cli::view(factory, viewOptions);
        if (*edit) {
            editOptions.openBrowser = !noBrowser;
            return strata::editor::edit(factory, editOptions);
        }
    } catch (const strata::UsageError& e) {
        std::fprintf(stderr, "strata: usage error: %s\n", strata::oneLine(e.what()).c_str());
        return 2;
    } catch (const strata::RunCancelled& e) {  // Ctrl-C (apps/commands.cpp): what was written stays
        std::fprintf(stderr, "strata: interrupted: %s\n", strata::oneLine(e.what()).c_str());
        return 130;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata: error: %s\n", strata::oneLine(e.what()).c_str());
        return 1;
    } catch (...) {
        std::fprintf(stderr, "strata: error: unknown failure\n");
        return 1;
    }
    return 2;
}
