#include "processor.h"

#include <cassert>
#include <string>
#include <vector>

#include "error.h"
#include "strings.h"

namespace strata {

Processor::Processor(std::string identifier) : identifier_(std::move(identifier)) {}

Processor::~Processor() = default;

template <typename T>
static T* findByIdentifier(const std::vector<T*>& items, std::string_view identifier) {
    for (T* item : items) {
        if (item->identifier() == identifier)
            return item;
    }
    return nullptr;
}

InportBase* Processor::inport(std::string_view identifier) const {
    return findByIdentifier(inports_, identifier);
}
OutportBase* Processor::outport(std::string_view identifier) const {
    return findByIdentifier(outports_, identifier);
}
Property* Processor::findProperty(std::string_view identifier) const {
    return findByIdentifier(properties_, identifier);
}
Property* Processor::property(std::string_view identifier) const {
    if (Property* found = findProperty(identifier))
        return found;
    std::vector<std::string> names;
    for (const Property* p : properties_)
        names.push_back(p->identifier());
    throw Error(info().identifier + " '" + identifier_ + "' has no property '" +
                std::string(identifier) + "'" + didYouMean(identifier, names) +
                " (properties: " + joinList(names) + ")");
}

void Processor::invalidate(InvalidationLevel level) {
    valid_ = false;
    if (level == InvalidationLevel::Resources)
        resourcesValid_ = false;
}

void Processor::setValid() {
    valid_ = true;
    resourcesValid_ = true;
}

void Processor::run() {
    if (!resourcesValid_) {
        initializeResources();
        resourcesValid_ = true;
    }
    process();
    valid_ = true;
}

void Processor::addPort(InportBase& port) {
    assert(!inport(port.identifier()) && !outport(port.identifier()));
    port.setOwner(this);
    inports_.push_back(&port);
}

void Processor::addPort(OutportBase& port) {
    assert(!inport(port.identifier()) && !outport(port.identifier()));
    port.setOwner(this);
    outports_.push_back(&port);
}

void Processor::addProperty(Property& property) {
    assert(!findProperty(property.identifier()));
    property.setOwner(this);
    properties_.push_back(&property);
}

}  // namespace strata
