#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "processor.h"

namespace strata {

// Creates processors by type identifier. Modules register their processors here; the workspace
// loader and the command line create and list them from here. Each type remembers the module
// that registered it: "hybrid" for the built-in processors (registerHybridModule), a plugin
// module's name (hybrid/module.h), or "program" for a program's own.
class ProcessorFactory {
public:
    using Creator = std::function<std::unique_ptr<Processor>(const std::string& identifier)>;
    static constexpr const char* kProgramModule = "program";

    // Throws Error "ProcessorFactory: processor type 'X' of module 'b' is already registered by
    // module 'a'" (the same text when a == b).
    void registerProcessor(const ProcessorInfo& info, Creator creator,
                           const std::string& module = kProgramModule);
    // P has a constructor P(std::string identifier) and a static processorInfo().
    template <typename P>
    void registerProcessor(const std::string& module = kProgramModule) {
        registerProcessor(
            P::processorInfo(),
            [](const std::string& identifier) { return std::make_unique<P>(identifier); }, module);
    }
    // Adds every type of `other` with its module; nothing is added when one of them is taken
    // (the error above, for the first taken type).
    void add(const ProcessorFactory& other);

    // Throws Error "unknown processor type 'X' (did you mean: Y?) (is its module loaded?
    // --module FILE or STRATA_MODULE_PATH)", the first parenthesis only with a close name.
    std::unique_ptr<Processor> create(const std::string& type, const std::string& identifier) const;
    bool has(const std::string& type) const { return entries_.count(type) != 0; }
    const ProcessorInfo& info(const std::string& type) const;
    // Registered type identifiers, sorted.
    std::vector<std::string> types() const;
    // The module that registered `type`; throws like info() when unknown.
    const std::string& module(const std::string& type) const;
    // The modules that registered processors here, sorted.
    std::vector<std::string> modules() const;

    // What `strata info --json` prints for `type`: describeProcessor() of a throw-away instance
    // (constructors never touch OpenGL) with the type's module.
    Json describe(const std::string& type) const;
    // describe() of every registered type, sorted by type.
    Json describeAll() const;

private:
    struct Entry {
        ProcessorInfo info;
        Creator creator;
        std::string module;
    };
    std::map<std::string, Entry> entries_;
};

// How `strata info --json` describes a processor: {"type", "module", "name", "category",
// "help", "inports", "outports", "properties"}, "module" left out when empty. With `values`,
// each property also has its current "value" and "properties" is there even when empty: the
// live form editors show (the Python module's info(), strata edit's nodes).
Json describeProcessor(const Processor& processor, const std::string& module, bool values = false);

}  // namespace strata
