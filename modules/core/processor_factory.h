#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "processor.h"

namespace strata {

// Creates processors by type identifier. Modules register their processors here; the workspace
// loader and the command line create and list them from here.
class ProcessorFactory {
public:
    using Creator = std::function<std::unique_ptr<Processor>(const std::string& identifier)>;

    void registerProcessor(const ProcessorInfo& info, Creator creator);
    // P has a constructor P(std::string identifier) and a static processorInfo().
    template <typename P>
    void registerProcessor() {
        registerProcessor(P::processorInfo(), [](const std::string& identifier) {
            return std::make_unique<P>(identifier);
        });
    }

    // Throws Error "unknown processor type 'X' (did you mean: Y?)".
    std::unique_ptr<Processor> create(const std::string& type, const std::string& identifier) const;
    bool has(const std::string& type) const { return entries_.count(type) != 0; }
    const ProcessorInfo& info(const std::string& type) const;
    // Registered type identifiers, sorted.
    std::vector<std::string> types() const;

    // What `strata info --json` prints for `type`: its info, ports and properties
    // ({"type", "name", "category", "help", "inports", "outports", "properties"}). Creates a
    // throw-away instance (constructors never touch OpenGL).
    Json describe(const std::string& type) const;
    // describe() of every registered type, sorted by type.
    Json describeAll() const;

private:
    struct Entry {
        ProcessorInfo info;
        Creator creator;
    };
    std::map<std::string, Entry> entries_;
};

}  // namespace strata
