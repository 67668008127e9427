#include "commands.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <regex>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "gl/capabilities.h"
#include "gl/context.h"
#include "hybrid/hybrid_module.h"

namespace strata::cli {
namespace {

ProcessorFactory makeFactory() {
    ProcessorFactory factory;
    registerHybridModule(factory);
    return factory;
}

// "id.property=value": value is JSON if it parses as JSON, else taken as a string, so both
// --set look.opacity=0.4 and --set src.file=heart.vtk work.
void applyAssignment(Network& network, const std::string& assignment) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos) {
        throw UsageError("--set '" + assignment + "': expected ID.PROPERTY=VALUE");
    }
    const std::string path = assignment.substr(0, equals);
    const std::string text = assignment.substr(equals + 1);
    Property* property = nullptr;
    try {
        property = &network.property(path);
    } catch (const Error& e) {
        throw UsageError(std::string("--set ") + path + ": " +
                         (std::string(e.what()).rfind("network: ", 0) == 0
                              ? std::string(e.what()).substr(9)
                              : std::string(e.what())));
    }
    Json value = Json::parse(text, nullptr, false);
    if (value.is_discarded()) value = text;
    try {
        property->setJson(value, "--set " + path);
    } catch (const Error& e) {
        throw UsageError(e.what());
    }
}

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

}  // namespace

int run(const RunOptions& options) {
    // A bad STRATA_GL is a usage error; check it before anything else runs.
    gl::contextModeFromEnvironment();
    const ProcessorFactory factory = makeFactory();
    Network network;
    loadWorkspace(network, factory, options.workspace);
    for (const auto& assignment : options.assignments) applyAssignment(network, assignment);
    if (!options.size.empty()) {
        const glm::ivec2 size = parseSize(options.size);
        for (const auto& p : network.processors()) {
            if (p->info().identifier == "FragmentCollector") {
                p->property("size")->setJson(Json::array({size.x, size.y}), "--size");
            }
        }
    }
    if (!options.outputDirectory.empty()) {
        for (const auto& p : network.processors()) {
            if (p->info().identifier == "ImageWriter") {
                p->property("directory")->setJson(options.outputDirectory, "--output");
            }
        }
    }

    const ExecutionPlan plan = network.compile();
    if (plan.order().empty()) {
        throw Error(options.workspace + ": nothing to run: the workspace has no ImageWriter");
    }
    const RunStatistics stats = plan.run();
    for (const auto& record : stats.ran) {
        if (record.statistics.contains("file")) {
            std::cout << "wrote " << record.statistics["file"].get<std::string>() << "\n";
        }
    }
    if (!options.statsFile.empty()) {
        Json j;
        j["workspace"] = options.workspace;
        if (gl::Context::hasShared()) j["gl"] = glInfoJson();
        j["run"] = stats.toJson();
        writeTextFileAtomically(options.statsFile, formatJson(j));
    }
    return 0;
}

int validate(const std::string& workspace) {
    const ProcessorFactory factory = makeFactory();
    Network network;
    loadWorkspace(network, factory, workspace);
    const ExecutionPlan plan = network.compile();
    // Every file a planned processor names must exist; reading them is left to `run`.
    for (const Processor* p : plan.order()) {
        for (const Property* property : p->properties()) {
            if (const auto* file = dynamic_cast<const FilePathProperty*>(property)) {
                file->resolve();
            }
        }
    }
    std::size_t unused = network.processors().size() - plan.order().size();
    std::cout << workspace << ": valid (" << network.processors().size() << " processors, "
              << network.connections().size() << " connections";
    if (unused > 0) std::cout << "; " << unused << " feed no ImageWriter and would not run";
    std::cout << ")\n";
    return 0;
}

int info(bool json) {
    const ProcessorFactory factory = makeFactory();
    Json processors = Json::array();
    for (const auto& type : factory.types()) {
        const auto instance = factory.create(type, "info");
        const ProcessorInfo& pi = instance->info();
        Json p;
        p["type"] = pi.identifier;
        p["name"] = pi.displayName;
        p["category"] = pi.category;
        p["help"] = pi.help;
        for (const InportBase* in : instance->inports()) {
            p["inports"].push_back({{"id", in->identifier()},
                                    {"type", in->dataTypeName()},
                                    {"multi", in->isMulti()},
                                    {"optional", in->isOptional()},
                                    {"help", in->help()}});
        }
        for (const OutportBase* out : instance->outports()) {
            p["outports"].push_back(
                {{"id", out->identifier()}, {"type", out->dataTypeName()}, {"help", out->help()}});
        }
        for (const Property* property : instance->properties()) {
            p["properties"].push_back(property->describe());
        }
        processors.push_back(std::move(p));
    }

    Json glJson;
    std::string glError;
    try {
        glJson = glInfoJson();
        const gl::Capabilities caps = gl::queryCapabilities();
        glJson["capabilities"] = {{"computeShaders", caps.computeShaders},
                                  {"shaderStorageBuffers", caps.shaderStorageBuffers},
                                  {"imageLoadStore", caps.imageLoadStore},
                                  {"atomicCounters", caps.atomicCounters},
                                  {"timerQueries", caps.timerQueries},
                                  {"maxTextureSize", caps.maxTextureSize},
                                  {"max3DTextureSize", caps.max3DTextureSize},
                                  {"maxShaderStorageBlockSize", caps.maxShaderStorageBlockSize},
                                  {"maxComputeWorkGroupInvocations",
                                   caps.maxComputeWorkGroupInvocations}};
    } catch (const Error& e) {
        glError = e.what();
    }

    if (json) {
        Json j;
        j["version"] = STRATA_VERSION;
        if (glError.empty()) {
            j["gl"] = glJson;
        } else {
            j["gl"] = {{"error", glError}};
        }
        j["processors"] = processors;
        std::cout << formatJson(j);
    } else {
        std::cout << "Strata " << STRATA_VERSION << "\n\nOpenGL\n";
        if (glError.empty()) {
            std::cout << "  platform  " << glJson["platform"].get<std::string>() << "\n"
                      << "  vendor    " << glJson["vendor"].get<std::string>() << "\n"
                      << "  renderer  " << glJson["renderer"].get<std::string>() << "\n"
                      << "  version   " << glJson["version"].get<std::string>() << "\n"
                      << "  GLSL      " << glJson["glsl"].get<std::string>() << "\n";
            for (auto it = glJson["capabilities"].begin(); it != glJson["capabilities"].end(); ++it) {
                std::cout << "  " << it.key() << " " << it.value().dump() << "\n";
            }
        } else {
            std::cout << "  unavailable: " << glError << "\n";
        }
        std::cout << "\nProcessors\n";
        for (const auto& p : processors) {
            std::cout << "\n  " << p["type"].get<std::string>() << " ("
                      << p["category"].get<std::string>() << ")\n    "
                      << p["help"].get<std::string>() << "\n";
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
                    std::cout << " {" << joinList(prop["options"].get<std::vector<std::string>>(), "|") << "}";
                }
                std::cout << "\n        " << prop["help"].get<std::string>() << "\n";
            }
        }
    }
    if (!glError.empty()) throw Error(glError);
    return 0;
}

}  // namespace strata::cli
