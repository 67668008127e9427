#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "json_format.h"
#include "port.h"
#include "property.h"

namespace strata {

class Network;

// What a processor type is, in one place: the identifier workspaces use, how people see it, and
// what it does.
struct ProcessorInfo {
    std::string identifier;   // "IsoSurface"
    std::string displayName;  // "Iso Surface"
    std::string category;     // "Geometry"
    std::string help;
};

// A node of the dataflow network. Subclasses declare their ports and properties as members,
// register them in the constructor with addPort/addProperty, and do their work in process().
//
// Validity: a processor starts invalid; a changed property or new input data invalidates it; the
// execution plan runs invalid processors and then marks them valid. A change with level
// Resources also calls initializeResources() before the next process().
class Processor {
public:
    explicit Processor(std::string identifier);
    virtual ~Processor();
    Processor(const Processor&) = delete;
    Processor& operator=(const Processor&) = delete;

    virtual const ProcessorInfo& info() const = 0;
    virtual void process() = 0;
    virtual void initializeResources() {}
    // Per-run figures that belong in `strata run --stats` (fragments stored, GPU times, ...).
    virtual Json statistics() const { return Json::object(); }
    // Called by the workspace loader after it set the properties a saved entry names (the
    // object, possibly empty): a processor can give a property another value in workspaces
    // that say nothing about it (FragmentCollector: fit for a workspace that sets no camera).
    virtual void loaded(const Json& /*savedProperties*/) {}
    // Processors this one must run after although it reads no port of theirs: the plan puts
    // them (and what they need) before it. FragmentCollector with fit: the volumes its
    // compositors cast, so that the fit frames them too.
    virtual std::vector<Processor*> runsAfter() const { return {}; }

    const std::string& identifier() const { return identifier_; }
    const std::vector<InportBase*>& inports() const { return inports_; }
    const std::vector<OutportBase*>& outports() const { return outports_; }
    const std::vector<Property*>& properties() const { return properties_; }
    InportBase* inport(std::string_view identifier) const;
    OutportBase* outport(std::string_view identifier) const;
    // The property of that identifier; throws Error "<Type> '<id>' has no property 'x' (did
    // you mean: y?) (properties: ...)" when there is none, so a typo cannot become a null
    // pointer. findProperty is the nullable lookup, for code that asks whether one exists.
    Property* property(std::string_view identifier) const;
    Property* findProperty(std::string_view identifier) const;
    // A processor without outports writes its results somewhere else (a file): it is a sink.
    bool isSink() const { return outports_.empty(); }

    void invalidate(InvalidationLevel level);
    bool isValid() const { return valid_; }
    bool needsResources() const { return !resourcesValid_; }
    void setValid();

    Network* network() const { return network_; }

    // Creates resources if needed, then processes. Used by the execution plan.
    void run();

protected:
    void addPort(InportBase& port);
    void addPort(OutportBase& port);
    void addProperty(Property& property);

private:
    friend class Network;
    std::string identifier_;
    std::vector<InportBase*> inports_;
    std::vector<OutportBase*> outports_;
    std::vector<Property*> properties_;
    Network* network_ = nullptr;
    bool valid_ = false;
    bool resourcesValid_ = false;
};

}  // namespace strata
