#include "processor_factory.h"

#include <set>

#include "error.h"
#include "strings.h"

namespace strata {

namespace {

Error takenError(const std::string& type, const std::string& module, const std::string& holder) {
    return Error("ProcessorFactory: processor type '" + type + "' of module '" + module +
                 "' is already registered by module '" + holder + "'");
}

}  // namespace

void ProcessorFactory::registerProcessor(const ProcessorInfo& info, Creator creator,
                                         const std::string& module) {
    if (auto it = entries_.find(info.identifier); it != entries_.end())
        throw takenError(info.identifier, module, it->second.module);
    entries_.emplace(info.identifier, Entry{info, std::move(creator), module});
}

void ProcessorFactory::add(const ProcessorFactory& other) {
    for (const auto& [type, entry] : other.entries_) {
        if (auto it = entries_.find(type); it != entries_.end())
            throw takenError(type, entry.module, it->second.module);
    }
    for (const auto& [type, entry] : other.entries_)
        entries_.emplace(type, entry);
}

const ProcessorInfo& ProcessorFactory::info(const std::string& type) const {
    auto it = entries_.find(type);
    if (it == entries_.end()) {
        // A close name may be a typo, or a plugin processor whose name resembles a built-in
        // one (VolumeSlice, VolumeSource): say both.
        throw Error("unknown processor type '" + type + "'" + didYouMean(type, types()) +
                    " (is its module loaded? --module FILE or STRATA_MODULE_PATH)");
    }
    return it->second.info;
}

const std::string& ProcessorFactory::module(const std::string& type) const {
    info(type);  // throws when unknown
    return entries_.at(type).module;
}

std::vector<std::string> ProcessorFactory::modules() const {
    std::set<std::string> names;
    for (const auto& [type, entry] : entries_)
        names.insert(entry.module);
    return {names.begin(), names.end()};
}

std::unique_ptr<Processor> ProcessorFactory::create(const std::string& type,
                                                    const std::string& identifier) const {
    info(type);  // throws with suggestions when unknown
    return entries_.at(type).creator(identifier);
}

Json ProcessorFactory::describe(const std::string& type) const {
    // create() explains an unknown type (did you mean, is its module loaded) before module().
    auto processor = create(type, "info");
    return describeProcessor(*processor, module(type));
}

Json describeProcessor(const Processor& processor, const std::string& module, bool values) {
    const ProcessorInfo& pi = processor.info();
    Json p;
    p["type"] = pi.identifier;
    if (!module.empty())
        p["module"] = module;
    p["name"] = pi.displayName;
    p["category"] = pi.category;
    p["help"] = pi.help;
    for (const InportBase* in : processor.inports()) {
        p["inports"].push_back({{"id", in->identifier()},
                                {"type", in->dataTypeName()},
                                {"multi", in->isMulti()},
                                {"optional", in->isOptional()},
                                {"help", in->help()}});
    }
    for (const OutportBase* out : processor.outports()) {
        p["outports"].push_back(
            {{"id", out->identifier()}, {"type", out->dataTypeName()}, {"help", out->help()}});
    }
    if (values)
        p["properties"] = Json::array();
    for (const Property* property : processor.properties()) {
        Json description = property->describe();
        if (values)
            description["value"] = property->toJson();
        p["properties"].push_back(std::move(description));
    }
    return p;
}

Json ProcessorFactory::describeAll() const {
    Json all = Json::array();
    for (const auto& type : types())
        all.push_back(describe(type));
    return all;
}

std::vector<std::string> ProcessorFactory::types() const {
    std::vector<std::string> out;
    for (const auto& [type, entry] : entries_)
        out.push_back(type);
    return out;
}

}  // namespace strata
