#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace strata {

class ProcessorFactory;

// A plugin module this process has loaded (hybrid/module.h says how to write one).
struct LoadedModule {
    std::string name;                     // as its STRATA_MODULE names it
    std::filesystem::path file;           // canonical
    std::string strataVersion;            // the Strata it was built against (= this one)
    std::vector<std::string> processors;  // the types it registered, sorted
};

// Loads the plugin module in `file` and adds its processors to `factory`, under the module's
// name (ProcessorFactory::module).
//  - The file is opened once per process (dlopen, every symbol resolved now) and never closed:
//    its code backs every processor it made. Its registration function runs once per process;
//    each factory it is loaded into gets the processors that registration made. Loading it
//    into the same factory again does nothing.
//  - Before any of its C++ runs, the module must name the same Strata version
//    (STRATA_VERSION_STRING, exactly) and C++ library (STRATA_ABI_TAG) as this Strata.
// Throws Error, one line starting with the file:
//   "FILE: module file not found", "FILE: cannot load: <dlerror>",
//   "FILE: not a Strata module (no strata_module_info; declare one with STRATA_MODULE)",
//   "FILE: built against Strata 0.0.9; this is Strata 0.1.0 — rebuild it against 0.1.0",
//   "FILE: module 'x' is already loaded from OTHER", a taken processor type (naming both
//   modules), or what the module's registration threw.
// Safe to call from several threads.
LoadedModule loadModule(const std::filesystem::path& file, ProcessorFactory& factory);

// Loads every module that `pathList` names: colon-separated files or folders (a folder: the
// *.so files in it, in the order of their names); empty entries are skipped. `origin` starts
// the message of an entry that does not exist ("STRATA_MODULE_PATH: '/x': no such file or
// folder"); the modules' own errors are loadModule's.
std::vector<LoadedModule> loadModules(const std::string& pathList, ProcessorFactory& factory,
                                      const std::string& origin);

// loadModules($STRATA_MODULE_PATH); nothing when it is unset or empty.
std::vector<LoadedModule> loadModulesFromEnvironment(ProcessorFactory& factory);

// Every module this process has loaded, in the order they were first loaded.
std::vector<LoadedModule> loadedModules();

}  // namespace strata
