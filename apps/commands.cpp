#include "commands.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>

#include "core/error.h"
#include "core/execution_plan.h"
#include "core/install_paths.h"
#include "core/limits.h"
#include "core/network.h"
#include "core/output_file.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "data/animation.h"
#include "data/batch.h"
#include "data/data_properties.h"
#include "data/roles.h"
#include "distribute.h"
#include "gl/capabilities.h"
#include "gl/context.h"
#include "gl/shader_source.h"
#include "hybrid/hybrid_module.h"
#include "hybrid/module_loader.h"
#include "io/reader_support.h"
#include "mpi_job.h"

namespace strata::cli {

ProcessorFactory makeFactory(const std::vector<std::string>& modules) {
    ProcessorFactory factory;
    registerHybridModule(factory);
    loadModulesFromEnvironment(factory);
    for (const std::string& file : modules) {
        if (file.empty())
            throw UsageError("--module: the file name is empty");
        loadModule(file, factory);
    }
    return factory;
}

namespace {

glm::ivec2 parseSize(const std::string& text) {
    static const std::regex pattern(R"((\d{1,5})x(\d{1,5}))");
    std::smatch match;
    if (!std::regex_match(text, match, pattern)) {
        throw UsageError("--size '" + text + "': expected WIDTHxHEIGHT, e.g. 800x600");
    }
    const glm::ivec2 size(std::stoi(match[1]), std::stoi(match[2]));
    if (size.x < 1 || size.y < 1 || size.x > 16384 || size.y > 16384) {
        throw UsageError("--size '" + text + "': width and height must be 1 to 16384");
    }
    return size;
}

void loadWorkspace(Network& network, const ProcessorFactory& factory, const std::string& file) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
        throw Error(file + ": workspace file not found");
    }
    Workspace::load(network, factory, file);
}

Json glInfoJson() {
    const auto& contextInfo = gl::Context::shared().info();
    Json j;
    j["platform"] = contextInfo.platform;
    j["vendor"] = contextInfo.vendor;
    j["renderer"] = contextInfo.renderer;
    j["version"] = contextInfo.version;
    j["glsl"] = contextInfo.glslVersion;
    return j;
}

// The cameras of an animation (modules/data/animation.h): N frames orbiting the first
// FragmentCollector's camera, or a workspace camera path with the properties it animates.
Animation commandAnimation(Network& network, const RunOptions& options) {
    if (options.orbit > 0)
        return orbitAnimation(network, options.orbit, options.workspace + ": --orbit");
    const Json& paths = network.cameraPaths();
    if (!paths.contains(options.path)) {
        std::vector<std::string> names;
        for (auto it = paths.begin(); it != paths.end(); ++it)
            names.push_back(it.key());
        throw UsageError(
            "--path '" + options.path + "': the workspace has no such camera path" +
            (names.empty() ? std::string(" (it has none)") : " (paths: " + joinList(names) + ")"));
    }
    return pathAnimation(network, options.path,
                         options.workspace + ": cameraPaths." + options.path);
}

// Ctrl-C during `strata run` on one process: the first stops the run at the next safe point
// between processors, so that no frame is left half written and the exit says how far it
// got (130); a second ends the process at once, as without this (SA_RESETHAND). Under mpirun
// the job's own failure handling applies instead.
class Interruptible {
public:
    explicit Interruptible(bool on) {
        if (!on)
            return;
        requested_ = false;
        struct sigaction action {};
        action.sa_handler = [](int) { requested_ = true; };
        sigemptyset(&action.sa_mask);
        action.sa_flags = SA_RESETHAND;
        installed_ = ::sigaction(SIGINT, &action, &previous_) == 0;
    }
    ~Interruptible() {
        if (installed_)
            ::sigaction(SIGINT, &previous_, nullptr);
    }
    Interruptible(const Interruptible&) = delete;
    Interruptible& operator=(const Interruptible&) = delete;

    // Between processors only: a frame keeps its single pass (RunControl::split).
    RunControl control() const {
        RunControl c;
        c.cancelled = [] { return requested_.load(); };
        c.split = false;
        return c;
    }

private:
    static inline std::atomic<bool> requested_{false};  // lock-free: safe in a handler
    struct sigaction previous_ {};
    bool installed_ = false;
};

// One line per frame into a pipe or file; a bar that redraws itself on a terminal.
void showProgress(int done, int total, double milliseconds) {
    if (isatty(fileno(stderr))) {
        const int width = 30;
        const int filled = total ? done * width / total : width;
        std::fprintf(stderr, "\r[%s%s] %d/%d frames, %.0f ms/frame",
                     std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                     done, total, milliseconds);
        if (done == total)
            std::fprintf(stderr, "\n");
    } else {
        std::fprintf(stderr, "frame %d/%d (%.0f ms)\n", done, total, milliseconds);
    }
}

// A label of a batch item for messages: "frame 3", "frame 3 look.opacity=0.4".
std::string itemLabel(const BatchItem& item, const std::vector<SweepAxis>& axes) {
    std::string label = item.frame >= 0 ? "frame " + std::to_string(item.frame) : std::string();
    for (std::size_t a = 0; a < axes.size(); ++a) {
        label += (label.empty() ? "" : " ") + axes[a].path + "=" + axes[a].texts[item.values[a]];
    }
    return label;
}

double millisecondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

// `strata run` on one process (`mpi` null) or as one rank of an MPI job, which renders the
// batch items rank, rank + size, ... (cyclic, so neighbouring frames of similar cost spread over
// the ranks). Fills `outcome` as it goes, so a rank that throws says where.
int runWorkspace(const ProcessorFactory& factory, const RunOptions& options, MpiJob* mpi,
                 RankOutcome& outcome, int& total) {
    const auto loadStart = std::chrono::steady_clock::now();
    Network network;
    loadWorkspace(network, factory, options.workspace);
    for (const auto& assignment : options.assignments)
        Workspace::applyAssignment(network, assignment);
    if (!options.size.empty()) {
        const glm::ivec2 size = parseSize(options.size);
        for (ViewRole* view : processorsWithRole<ViewRole>(network))
            view->sizeProperty().setJson(Json::array({size.x, size.y}), "--size");
    }
    if (options.fit) {
        for (ViewRole* view : processorsWithRole<ViewRole>(network))
            view->fitProperty().setJson(true, "--fit");
    }
    if (options.outputDirectory.empty()) {
        throw UsageError("--output: the folder name is empty");
    }
    network.outputPlaces().setDirectory(options.outputDirectory);
    for (const auto& folder : options.writable) {
        if (folder.empty())
            throw UsageError("--allow-write: the folder name is empty");
        network.outputPlaces().allow(folder);
    }

    const ExecutionPlan plan = network.compile();
    if (plan.order().empty()) {
        throw Error(options.workspace + ": nothing to run: the workspace has no ImageWriter");
    }
    if (options.orbit > 0 && !options.path.empty()) {
        throw UsageError("--orbit and --path cannot be used together");
    }
    const bool animated = options.orbit > 0 || !options.path.empty();
    if (options.interactive && !animated) {
        throw UsageError("--interactive needs --orbit or --path");
    }
    if (!options.frames.empty() && !animated) {
        throw UsageError("--frames '" + options.frames + "' needs --orbit or --path");
    }
    std::vector<SweepAxis> axes;
    for (const auto& sweep : options.sweeps)
        axes.push_back(parseSweep(sweep));
    checkSweep(network, axes);
    // --distribute data: every rank renders every item, its brick of the scene, and rank 0
    // writes the composite (apps/distribute.h).
    std::unique_ptr<DataParallelRun> dataParallel;
    if (options.distribute == "data")
        dataParallel = std::make_unique<DataParallelRun>(network, plan, mpi, options.workspace);

    const Interruptible interruptible(!mpi);
    if (!animated && axes.empty() && !mpi && !dataParallel) {
        const RunStatistics stats = plan.run(interruptible.control());
        for (const auto& record : stats.ran) {
            if (record.statistics.contains("file")) {
                std::cout << "wrote " << record.statistics["file"].get<std::string>() << "\n";
            }
        }
        if (!options.statsFile.empty()) {
            Json j;
            j["workspace"] = options.workspace;
            if (gl::Context::hasShared())
                j["gl"] = glInfoJson();
            j["run"] = stats.toJson();
            writeOutputFile(options.statsFile, formatJson(j));
        }
        return 0;
    }

    Animation animation;
    std::vector<int> frames;
    if (animated)
        animation = commandAnimation(network, options);
    Property* const cameraProperty = animation.camera;
    const std::vector<Camera>& cameras = animation.cameras;
    const std::vector<AnimatedProperty>& animatedProperties = animation.properties;
    if (animated) {
        // Every value a path gives is checked before anything renders (a series' time past its
        // last step fails only when read, in the frame that reads it).
        for (const AnimatedProperty& a : animatedProperties) {
            for (const SweepAxis& axis : axes) {
                if (axis.path == a.path) {
                    throw UsageError("--sweep " + axis.path + ": camera path '" + options.path +
                                     "' animates that property");
                }
            }
            const Json original = a.property->toJson();
            for (std::size_t k = 0; k < a.values.size(); ++k) {
                a.property->setJson(a.values[k], options.workspace + ": cameraPaths." +
                                                     options.path + ".properties." + a.path +
                                                     " (frame " + std::to_string(k) + ")");
            }
            a.property->setJson(original, a.path);
        }
        FrameRange range{0, static_cast<int>(cameras.size()), 1};
        if (!options.frames.empty())
            range = parseFrameRange(options.frames, static_cast<int>(cameras.size()));
        for (int i = range.first; i < range.last; i += range.step)
            frames.push_back(i);
    }
    if (options.interactive) {
        for (ViewRole* view : processorsWithRole<ViewRole>(network))
            view->movingProperty().setJson(true, "--interactive");
    }
    std::vector<Property*> swept;
    for (const SweepAxis& axis : axes)
        swept.push_back(&network.property(axis.path));
    const std::vector<BatchItem> items = batchItems(frames, axes);
    total = static_cast<int>(items.size());
    const int rank = mpi ? mpi->rank() : 0;
    const int ranks = mpi ? mpi->size() : 1;
    const std::size_t firstItem = dataParallel ? 0 : static_cast<std::size_t>(rank);
    const std::size_t itemStride = dataParallel ? 1 : static_cast<std::size_t>(ranks);
    const bool writes = !dataParallel || rank == 0;  // data-parallel: only rank 0 writes
    for (std::size_t i = firstItem; writes && i < items.size(); i += itemStride)
        outcome.unwritten.push_back(itemLabel(items[i], axes));
    const double loadMs = millisecondsSince(loadStart);

    Json frameStats = Json::array();
    double renderMs = 0.0;
    for (std::size_t i = firstItem; i < items.size(); i += itemStride) {
        const BatchItem& item = items[i];
        outcome.failedAt = itemLabel(item, axes);
        if (item.frame >= 0) {
            cameraProperty->setJson(PropertyTraits<Camera>::toJson(cameras[item.frame]), "camera");
            for (const AnimatedProperty& a : animatedProperties)
                a.property->setJson(a.values[static_cast<std::size_t>(item.frame)], a.path);
        }
        for (std::size_t a = 0; a < axes.size(); ++a)
            swept[a]->setJson(axes[a].values[item.values[a]], "--sweep " + axes[a].path);
        for (FrameWriterRole* writer : processorsWithRole<FrameWriterRole>(network)) {
            if (item.frame >= 0)
                writer->frameProperty().setJson(item.frame, "frame");
            writer->suffixProperty().setJson(item.suffix, "suffix");
        }
        RunStatistics stats;
        try {
            stats = dataParallel ? dataParallel->renderFrame() : plan.run(interruptible.control());
        } catch (const RunCancelled& e) {
            throw RunCancelled(std::string(e.what()) + ", at " + itemLabel(item, axes) + " of " +
                               std::to_string(items.size()) + " (" +
                               std::to_string(outcome.itemsDone) + " written)");
        }
        renderMs += stats.milliseconds;
        frameStats.push_back(stats.toJson());
        frameStats.back()["residentBytes"] = residentBytes();
        if (item.frame >= 0)
            frameStats.back()["frame"] = item.frame;
        for (std::size_t a = 0; a < axes.size(); ++a)
            frameStats.back()["sweep"][axes[a].path] = axes[a].values[item.values[a]];
        outcome.failedAt.clear();
        if (writes) {
            outcome.unwritten.erase(outcome.unwritten.begin());
            ++outcome.itemsDone;
        }
        for (const auto& record : stats.ran) {
            if (record.statistics.contains("file")) {
                std::cout << "wrote " << record.statistics["file"].get<std::string>() << "\n";
                if (options.written)
                    options.written->emplace_back(record.identifier,
                                                  record.statistics["file"].get<std::string>());
            }
        }
        std::cout.flush();
        if (mpi && writes)
            mpi->itemDone(stats.milliseconds, total, showProgress);
        else if (!mpi)
            showProgress(static_cast<int>(i + 1), total, stats.milliseconds);
    }
    outcome.statistics = {{"rank", rank},       {"items", outcome.itemsDone},
                          {"loadMs", loadMs},   {"renderMs", renderMs},
                          {"compositeMs", 0.0}, {"frames", std::move(frameStats)}};
    if (dataParallel)
        outcome.statistics.update(dataParallel->statistics());
    if (!mpi && !options.statsFile.empty()) {
        Json j;
        j["workspace"] = options.workspace;
        if (gl::Context::hasShared())
            j["gl"] = glInfoJson();
        j["frames"] = std::move(outcome.statistics["frames"]);
        writeOutputFile(options.statsFile, formatJson(j));
    }
    return 0;
}

// Rank 0's statistics of an MPI job: each rank's figures and the imbalance of their render
// times (the slowest over the mean; 1 is perfect balance).
Json jobStatistics(const RunOptions& options, const std::vector<RankOutcome>& outcomes) {
    Json j;
    j["workspace"] = options.workspace;
    if (gl::Context::hasShared())
        j["gl"] = glInfoJson();
    j["distribute"] = options.distribute;
    j["ranks"] = Json::array();
    double slowest = 0.0, sum = 0.0;
    for (const RankOutcome& o : outcomes) {
        j["ranks"].push_back(o.statistics);
        const double ms = o.statistics.value("renderMs", 0.0);
        slowest = std::max(slowest, ms);
        sum += ms;
    }
    const double mean = outcomes.empty() ? 0.0 : sum / static_cast<double>(outcomes.size());
    j["imbalance"] = mean > 0.0 ? slowest / mean : 1.0;
    if (options.distribute == "data")
        j.update(dataParallelSummary(j["ranks"]));
    return j;
}

}  // namespace

int run(const ProcessorFactory& factory, const RunOptions& options) {
    // A bad STRATA_GL is a usage error; check it before anything runs.
    gl::contextModeFromEnvironment();
    if (options.mpiTimeout <= 0.0)
        throw UsageError("--mpi-timeout: must be above 0 seconds");
    RankOutcome outcome;
    int total = 0;
    if (!launchRanks()) {
        if (options.movie.file.empty())
            return runWorkspace(factory, options, nullptr, outcome, total);
        return renderMovie(options, [&](const RunOptions& withList) {
            return runWorkspace(factory, withList, nullptr, outcome, total);
        });
    }
    if (!options.movie.file.empty())
        throw UsageError("--movie: not available under mpirun (encode the frames afterwards)");

    // One rank of an MPI job: its failure goes to rank 0, which reports it with the rank and the
    // item, while the other ranks finish theirs.
    MpiJob job(options.mpiTimeout);
    try {
        runWorkspace(factory, options, &job, outcome, total);
    } catch (const JobAbandoned& e) {
        outcome.exitCode = 1;
        outcome.stopped = true;
        outcome.message = e.what();
    } catch (const UsageError& e) {
        outcome.exitCode = 2;
        outcome.message = e.what();
    } catch (const std::exception& e) {
        outcome.exitCode = 1;
        outcome.message = e.what();
    }
    // Data-parallel: nobody waits for a failed rank's brick.
    if (outcome.exitCode != 0 && !outcome.stopped && options.distribute == "data")
        job.announceFailure();
    outcome.statistics["bytesSent"] = job.bytesSent();
    outcome.statistics["ranksOnNode"] = job.ranksOnThisNode();
    outcome.statistics["rasterizerThreads"] = job.rasterizerThreads();
    std::vector<RankOutcome> all;
    const int code = job.finish(outcome, total, showProgress, &all);
    if (job.rank() == 0 && !options.statsFile.empty() && code == 0)
        writeOutputFile(options.statsFile, formatJson(jobStatistics(options, all)));
    return code;
}

int validate(const ProcessorFactory& factory, const std::string& workspace) {
    Network network;
    loadWorkspace(network, factory, workspace);
    const ExecutionPlan plan = network.compile();
    // Every file a planned processor names must exist and be of a type its reader takes,
    // checked as the reader checks it first (io/reader_support.h); reading is left to `run`.
    for (const Processor* p : plan.order()) {
        for (const Property* property : p->properties()) {
            if (const auto* file = dynamic_cast<const FilePathProperty*>(property)) {
                const std::string path = file->resolve();
                if (!file->extensions().empty()) {
                    checkDataFileType(path, file->extensions(), p->info().identifier);
                }
            }
        }
    }
    std::size_t unused = network.processors().size() - plan.order().size();
    std::cout << workspace << ": valid (" << network.processors().size() << " processors, "
              << network.connections().size() << " connections";
    if (unused > 0)
        std::cout << "; " << unused << " feed no ImageWriter and would not run";
    std::cout << ")\n";
    return 0;
}

int reference(const ProcessorFactory& factory) {
    const Json processors = factory.describeAll();
    std::cout
        << "# Processor reference\n\n"
           "Generated by `strata info --markdown` from the registered processors; a test keeps "
           "this page equal to that output.\n";
    std::string category;
    for (const auto& p : processors) {
        std::cout << "\n## " << p["type"].get<std::string>() << "\n\n"
                  << "*" << p["category"].get<std::string>() << "*, module `"
                  << p["module"].get<std::string>() << "` — " << p["help"].get<std::string>()
                  << "\n\n";
        if (p.contains("inports") || p.contains("outports")) {
            std::cout << "| port | direction | data | notes |\n|---|---|---|---|\n";
            for (const auto& in : p.value("inports", Json::array())) {
                std::cout << "| `" << in["id"].get<std::string>() << "` | in | "
                          << in["type"].get<std::string>()
                          << (in["multi"].get<bool>() ? " (many)" : "") << " | "
                          << (in["optional"].get<bool>() ? "optional. " : "")
                          << in["help"].get<std::string>() << " |\n";
            }
            for (const auto& out : p.value("outports", Json::array())) {
                std::cout << "| `" << out["id"].get<std::string>() << "` | out | "
                          << out["type"].get<std::string>() << " | "
                          << out["help"].get<std::string>() << " |\n";
            }
            std::cout << "\n";
        }
        if (p.contains("properties")) {
            std::cout << "| property | type | default | range or options | help "
                         "|\n|---|---|---|---|---|\n";
            for (const auto& prop : p["properties"]) {
                std::string range;
                if (prop.contains("min"))
                    range = jsonText(prop["min"]) + " … " + jsonText(prop["max"]);
                if (prop.contains("options"))
                    range = joinList(prop["options"].get<std::vector<std::string>>(), ", ");
                std::string def = jsonText(prop["default"]);
                if (def.size() > 60)
                    def = def.substr(0, 57) + "...";
                std::cout << "| `" << prop["identifier"].get<std::string>() << "` | "
                          << prop["type"].get<std::string>() << " | `" << def << "` | " << range
                          << " | " << prop["help"].get<std::string>()
                          << (prop["invalidates"] == "resources" ? " (rebuilds shaders)" : "")
                          << " |\n";
            }
        }
    }
    return 0;
}

// The modules the factory's processors come from: the built-in one, then the plugin modules
// in the order they were loaded, each with its file and processor types.
Json modulesJson(const ProcessorFactory& factory) {
    Json modules = Json::array();
    Json builtIn = {{"name", kHybridModule}, {"builtIn", true}, {"processors", Json::array()}};
    for (const auto& type : factory.types()) {
        if (factory.module(type) == kHybridModule)
            builtIn["processors"].push_back(type);
    }
    modules.push_back(std::move(builtIn));
    const std::vector<std::string> present = factory.modules();
    for (const LoadedModule& m : loadedModules()) {
        if (std::find(present.begin(), present.end(), m.name) == present.end())
            continue;
        modules.push_back({{"name", m.name},
                           {"builtIn", false},
                           {"file", m.file.string()},
                           {"strataVersion", m.strataVersion},
                           {"processors", m.processors}});
    }
    return modules;
}

// Where this strata takes its shaders and data from (core/install_paths.h), and the
// environment overrides in effect.
Json pathsJson() {
    const StrataPaths& paths = strataPaths();
    Json shaders = Json::array();
    for (const auto& dir : gl::ShaderSearchPath::directories())
        shaders.push_back(dir.string());
    return {{"installed", paths.installed},
            {"shaders", shaders.empty() ? std::string() : shaders[0].get<std::string>()},
            {"shaderSearchPath", shaders},
            {"data", SearchPath::projectDataDirectory().string()},
            {"workspaces", paths.workspaces.string()}};
}

int info(const ProcessorFactory& factory, bool json) {
    const Json processors = factory.describeAll();

    Json glJson;
    std::string glError;
    try {
        glJson = glInfoJson();
        const gl::Capabilities caps = gl::queryCapabilities();
        glJson["capabilities"] = {
            {"computeShaders", caps.computeShaders},
            {"shaderStorageBuffers", caps.shaderStorageBuffers},
            {"imageLoadStore", caps.imageLoadStore},
            {"atomicCounters", caps.atomicCounters},
            {"timerQueries", caps.timerQueries},
            {"maxTextureSize", caps.maxTextureSize},
            {"max3DTextureSize", caps.max3DTextureSize},
            {"maxShaderStorageBlockSize", caps.maxShaderStorageBlockSize},
            {"maxComputeWorkGroupInvocations", caps.maxComputeWorkGroupInvocations}};
    } catch (const Error& e) {
        glError = e.what();
    }

    if (json) {
        Json j;
        j["version"] = STRATA_VERSION;
        j["paths"] = pathsJson();
        j["modules"] = modulesJson(factory);
        if (glError.empty()) {
            j["gl"] = glJson;
        } else {
            j["gl"] = {{"error", glError}};
        }
        j["processors"] = processors;
        std::cout << formatJson(j);
    } else {
        std::cout << "Strata " << STRATA_VERSION << "\n";
        const Json paths = pathsJson();
        std::cout << "  " << (paths["installed"].get<bool>() ? "installed" : "build tree")
                  << ": shaders " << paths["shaders"].get<std::string>() << ", data "
                  << paths["data"].get<std::string>() << "\n\nModules\n";
        for (const auto& m : modulesJson(factory)) {
            const std::size_t count = m["processors"].size();
            std::cout << "  " << m["name"].get<std::string>() << "  "
                      << (m["builtIn"].get<bool>() ? std::string("built in")
                                                   : m["file"].get<std::string>())
                      << " (" << count << (count == 1 ? " processor" : " processors") << ")\n";
        }
        std::cout << "\nOpenGL\n";
        if (glError.empty()) {
            std::cout << "  platform  " << glJson["platform"].get<std::string>() << "\n"
                      << "  vendor    " << glJson["vendor"].get<std::string>() << "\n"
                      << "  renderer  " << glJson["renderer"].get<std::string>() << "\n"
                      << "  version   " << glJson["version"].get<std::string>() << "\n"
                      << "  GLSL      " << glJson["glsl"].get<std::string>() << "\n";
            for (auto it = glJson["capabilities"].begin(); it != glJson["capabilities"].end();
                 ++it) {
                std::cout << "  " << it.key() << " " << it.value().dump() << "\n";
            }
        } else {
            std::cout << "  unavailable: " << glError << "\n";
        }
        std::cout << "\nProcessors\n";
        for (const auto& p : processors) {
            std::cout << "\n  " << p["type"].get<std::string>() << " ("
                      << p["category"].get<std::string>() << ", module "
                      << p["module"].get<std::string>() << ")\n    " << p["help"].get<std::string>()
                      << "\n";
            for (const auto& in : p.value("inports", Json::array())) {
                std::cout << "    in  " << in["id"].get<std::string>() << " : "
                          << in["type"].get<std::string>() << (in["multi"].get<bool>() ? "[]" : "")
                          << (in["optional"].get<bool>() ? " (optional)" : "") << "\n";
            }
            for (const auto& out : p.value("outports", Json::array())) {
                std::cout << "    out " << out["id"].get<std::string>() << " : "
                          << out["type"].get<std::string>() << "\n";
            }
            for (const auto& prop : p.value("properties", Json::array())) {
                std::cout << "    property " << prop["identifier"].get<std::string>() << " : "
                          << prop["type"].get<std::string>() << " = " << prop["default"].dump();
                if (prop.contains("min")) {
                    std::cout << " [" << prop["min"].dump() << ", " << prop["max"].dump() << "]";
                }
                if (prop.contains("options")) {
                    std::cout << " {"
                              << joinList(prop["options"].get<std::vector<std::string>>(), "|")
                              << "}";
                }
                std::cout << "\n        " << prop["help"].get<std::string>() << "\n";
            }
        }
    }
    if (!glError.empty())
        throw Error(glError);
    return 0;
}

}  // namespace strata::cli
