#include "module_loader.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <list>
#include <mutex>
#include <system_error>

#include "core/error.h"
#include "core/processor_factory.h"
#include "core/strings.h"
#include "core/version.h"
#include "hybrid/hybrid_module.h"
#include "hybrid/module.h"

namespace strata {
namespace fs = std::filesystem;
namespace {

// A module opened by this process: its handle stays open (its code backs the processors it
// made) and the processors its registration made are kept, to be added to each factory it is
// loaded into.
struct ModuleRecord {
    LoadedModule loaded;
    ProcessorFactory processors;
};

// Recursive, so that a module's registration may itself load a module it builds on.
std::recursive_mutex gMutex;
std::list<ModuleRecord> gModules;  // a list: records do not move while a registration runs

std::string lastDlError() {
    const char* message = dlerror();
    return message ? message : "unknown reason";
}

bool validName(const char* name) {
    if (!name || !*name)
        return false;
    for (const char* c = name; *c; ++c) {
        if (!std::isalnum(static_cast<unsigned char>(*c)) && *c != '_' && *c != '-')
            return false;
    }
    return true;
}

// Checks what the module says about itself, in the order that gives the most useful message:
// the version first (a module for another Strata may have another layout behind it).
void checkInfo(const StrataModuleInfo* info, const std::string& who) {
    if (!info)
        throw Error(who + ": strata_module_info() returned null");
    const char* version = info->strataVersion ? info->strataVersion : "(none)";
    if (std::strcmp(version, STRATA_VERSION_STRING) != 0) {
        throw Error(who + ": built against Strata " + version + "; this is Strata " +
                    STRATA_VERSION_STRING + " — rebuild it against " + STRATA_VERSION_STRING);
    }
    if (info->layout != STRATA_MODULE_LAYOUT) {
        throw Error(who + ": module info layout " + std::to_string(info->layout) +
                    "; this Strata reads layout " + std::to_string(STRATA_MODULE_LAYOUT) +
                    " — rebuild it with STRATA_MODULE from Strata " + STRATA_VERSION_STRING);
    }
    const char* abi = info->abiTag ? info->abiTag : "(none)";
    if (std::strcmp(abi, STRATA_ABI_TAG) != 0) {
        throw Error(who + ": built for the C++ library '" + abi + "'; this Strata uses '" +
                    STRATA_ABI_TAG + "' — rebuild it with the same standard library and mode");
    }
    if (!validName(info->name)) {
        throw Error(who + ": module name '" + std::string(info->name ? info->name : "") +
                    "' is not valid (letters, digits, '_' and '-' only, not empty)");
    }
    if (!info->registerModule)
        throw Error(who + ": module '" + info->name + "' has no registration function");
    if (std::strcmp(info->name, kHybridModule) == 0 ||
        std::strcmp(info->name, ProcessorFactory::kProgramModule) == 0) {
        throw Error(who + ": module name '" + info->name +
                    "' is reserved (the built-in processors and a program's own)");
    }
}

// Opens `file` (canonical), checks it and runs its registration; the caller holds gMutex.
ModuleRecord& open(const fs::path& file) {
    const std::string who = file.string();
    for (ModuleRecord& record : gModules) {
        if (record.loaded.file == file)
            return record;
    }
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        // dlerror() starts with the file's name; say it once.
        std::string reason = lastDlError();
        if (reason.rfind(who + ": ", 0) == 0)
            reason = reason.substr(who.size() + 2);
        throw Error(who + ": cannot load: " + reason);
    }
    // dlsym on the handle searches the module first, then the libraries it depends on;
    // Strata's own define no entry point, so a library without one is not a module.
    dlerror();
    using Entry = const StrataModuleInfo* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, STRATA_MODULE_ENTRY_POINT));
    if (!entry) {
        // The library may have run static constructors already; leave it loaded rather than
        // unload code that may have registered something.
        throw Error(who + ": not a Strata module (no " STRATA_MODULE_ENTRY_POINT
                          "; declare one with STRATA_MODULE)");
    }
    const StrataModuleInfo* info = entry();
    checkInfo(info, who);
    for (const ModuleRecord& record : gModules) {
        if (record.loaded.name == info->name) {
            throw Error(who + ": module '" + info->name + "' is already loaded from " +
                        record.loaded.file.string());
        }
    }

    ModuleRecord record;
    record.loaded.name = info->name;
    record.loaded.file = file;
    record.loaded.strataVersion = info->strataVersion;
    ModuleContext context(record.loaded.name, file, record.processors);
    try {
        info->registerModule(&context);
    } catch (const std::exception& e) {
        throw Error(who + ": module '" + record.loaded.name +
                    "' failed to register: " + oneLine(e.what()));
    } catch (...) {
        throw Error(who + ": module '" + record.loaded.name +
                    "' failed to register: unknown exception");
    }
    record.loaded.processors = record.processors.types();
    gModules.push_back(std::move(record));
    return gModules.back();
}

}  // namespace

LoadedModule loadModule(const fs::path& file, ProcessorFactory& factory) {
    std::error_code ec;
    if (!fs::exists(file, ec))
        throw Error(file.string() + ": module file not found");
    if (fs::is_directory(file, ec)) {
        throw Error(file.string() +
                    ": is a folder, not a module file (STRATA_MODULE_PATH takes folders)");
    }
    const fs::path canonical = fs::canonical(file, ec);
    if (ec)
        throw Error(file.string() + ": " + ec.message());

    std::lock_guard lock(gMutex);
    const ModuleRecord& record = open(canonical);
    const LoadedModule& loaded = record.loaded;
    const bool present = std::all_of(
        loaded.processors.begin(), loaded.processors.end(), [&](const std::string& type) {
            return factory.has(type) && factory.module(type) == loaded.name;
        });
    if (present)
        return loaded;
    const std::vector<std::string> names = factory.modules();
    if (std::find(names.begin(), names.end(), loaded.name) != names.end()) {
        throw Error(canonical.string() + ": module name '" + loaded.name +
                    "' is taken: the factory already has processors of that module");
    }
    try {
        factory.add(record.processors);
    } catch (const Error& e) {
        throw Error(canonical.string() + ": " + e.what());
    }
    return loaded;
}

std::vector<LoadedModule> loadModules(const std::string& pathList, ProcessorFactory& factory,
                                      const std::string& origin) {
    std::vector<LoadedModule> out;
    std::size_t start = 0;
    while (start <= pathList.size()) {
        const std::size_t end = std::min(pathList.find(':', start), pathList.size());
        const fs::path entry = pathList.substr(start, end - start);
        start = end + 1;
        if (entry.empty())
            continue;
        std::error_code ec;
        if (fs::is_directory(entry, ec)) {
            std::vector<fs::path> files;
            for (fs::directory_iterator it(entry, ec), done; !ec && it != done; it.increment(ec)) {
                std::error_code fileError;
                if (it->path().extension() == ".so" && fs::is_regular_file(it->path(), fileError))
                    files.push_back(it->path());
            }
            if (ec)
                throw Error(origin + ": '" + entry.string() + "': " + ec.message());
            std::sort(files.begin(), files.end());
            for (const fs::path& file : files)
                out.push_back(loadModule(file, factory));
        } else if (fs::exists(entry, ec)) {
            out.push_back(loadModule(entry, factory));
        } else {
            throw Error(origin + ": '" + entry.string() + "': no such file or folder");
        }
    }
    return out;
}

std::vector<LoadedModule> loadModulesFromEnvironment(ProcessorFactory& factory) {
    const char* list = std::getenv("STRATA_MODULE_PATH");
    if (!list || !*list)
        return {};
    return loadModules(list, factory, "STRATA_MODULE_PATH");
}

std::vector<LoadedModule> loadedModules() {
    std::lock_guard lock(gMutex);
    std::vector<LoadedModule> out;
    for (const ModuleRecord& record : gModules)
        out.push_back(record.loaded);
    return out;
}

}  // namespace strata
