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

std::vector<std::string> ProcessorFactory::types() const {
    std::vector<std::string> out;
    for (const auto& [type, entry] : entries_) out.push_back(type);
    return out;
}

}  // namespace strata
