#include "port.h"

#include "processor.h"

namespace strata {

Port::Port(std::string identifier, std::string help)
    : identifier_(std::move(identifier)), help_(std::move(help)) {}

std::string Port::path() const {
    return owner_ ? owner_->identifier() + "." + identifier_ : identifier_;
}

void OutportBase::notifyNewData() {
    for (InportBase* inport : connections_) {
        if (inport->owner())
            inport->owner()->invalidate(InvalidationLevel::Output);
    }
}

InportBase::InportBase(std::string identifier, std::string help, bool optional, bool multi)
    : Port(std::move(identifier), std::move(help)), optional_(optional), multi_(multi) {}

}  // namespace strata
