#include "processor_factory.h"

#include "error.h"
#include "strings.h"

namespace strata {

void ProcessorFactory::registerProcessor(const ProcessorInfo& info, Creator creator) {
    if (has(info.identifier)) {
        throw Error("ProcessorFactory: processor type '" + info.identifier +
                    "' is registered twice");
    }
    entries_.emplace(info.identifier, Entry{info, std::move(creator)});
}

const ProcessorInfo& ProcessorFactory::info(const std::string& type) const {
    auto it = entries_.find(type);
    if (it == entries_.end()) {
        throw Error("unknown processor type '" + type + "'" + didYouMean(type, types()));
    }
    return it->second.info;
}

std::unique_ptr<Processor> ProcessorFactory::create(const std::string& type,
                                                    const std::string& identifier) const {
    info(type);  // throws with suggestions when unknown
    return entries_.at(type).creator(identifier);
}

Json ProcessorFactory::describe(const std::string& type) const {
    const auto instance = create(type, "info");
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
