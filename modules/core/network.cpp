#include "network.h"

#include <algorithm>
#include <cctype>
#include <functional>
#include <set>

#include "error.h"
#include "strings.h"

namespace strata {

Network::Network() = default;

Network::~Network() {
    // Links hold observers on properties of processors that are about to go.
    while (!links_.empty())
        unlink(*links_.back().from, *links_.back().to);
}

// Ids name files (an ImageWriter writes <id>_<frame>.png), so they are also kept well under
// the file systems' 255-byte limit on a name.
constexpr std::size_t kMaxIdentifierLength = 128;

static bool validIdentifier(const std::string& id) {
    if (id.empty() || std::isdigit(static_cast<unsigned char>(id[0])) || id[0] == '-')
        return false;
    if (id.size() > kMaxIdentifierLength)
        return false;
    return std::all_of(id.begin(), id.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
}

void Network::checkIdentifier(const std::string& id) {
    if (!validIdentifier(id)) {
        // Quoted as JSON, so a newline or a control character in it shows as an escape and the
        // message stays one line.
        std::string shown = Json(id).dump(-1, ' ', false, Json::error_handler_t::replace);
        if (shown.size() > 60)
            shown = shown.substr(0, 50) + "...\" (" + std::to_string(id.size()) + " bytes)";
        throw Error("network: invalid processor identifier " + shown + " (use up to " +
                    std::to_string(kMaxIdentifierLength) +
                    " letters, digits, '_' and '-', not starting with a digit or '-')");
    }
}

Processor& Network::add(std::unique_ptr<Processor> processor) {
    const std::string& id = processor->identifier();
    checkIdentifier(id);
    if (find(id))
        throw Error("network: a processor named '" + id + "' already exists");
    processor->network_ = this;
    processors_.push_back(std::move(processor));
    ++revision_;
    return *processors_.back();
}

void Network::remove(std::string_view identifier) {
    Processor& processor = get(identifier);
    for (std::size_t i = connections_.size(); i-- > 0;) {
        const Connection c = connections_[i];
        if (c.from->owner() == &processor || c.to->owner() == &processor)
            disconnect(*c.from, *c.to);
    }
    for (std::size_t i = links_.size(); i-- > 0;) {
        const PropertyLink l = links_[i];
        if (l.from->owner() == &processor || l.to->owner() == &processor)
            unlink(*l.from, *l.to);
    }
    editorPositions_.erase(processor.identifier());
    std::erase_if(processors_, [&](const auto& p) { return p.get() == &processor; });
    ++revision_;
}

Processor* Network::find(std::string_view identifier) const {
    for (const auto& p : processors_) {
        if (p->identifier() == identifier)
            return p.get();
    }
    return nullptr;
}

Processor& Network::get(std::string_view identifier) const {
    if (Processor* p = find(identifier))
        return *p;
    std::vector<std::string> ids;
    for (const auto& p : processors_)
        ids.push_back(p->identifier());
    throw Error("network: no processor named '" + std::string(identifier) + "'" +
                didYouMean(identifier, ids));
}

template <typename T>
static std::vector<std::string> identifiersOf(const std::vector<T*>& items) {
    std::vector<std::string> ids;
    for (const T* item : items)
        ids.push_back(item->identifier());
    return ids;
}

OutportBase& Network::outport(const std::string& path) const {
    const auto [pid, port] = splitDotted(path, "network: outport");
    Processor& p = get(pid);
    if (OutportBase* out = p.outport(port))
        return *out;
    throw Error("network: " + p.info().identifier + " '" + pid + "' has no outport '" + port +
                "' (outports: " + joinList(identifiersOf(p.outports())) + ")");
}

InportBase& Network::inport(const std::string& path) const {
    const auto [pid, port] = splitDotted(path, "network: inport");
    Processor& p = get(pid);
    if (InportBase* in = p.inport(port))
        return *in;
    throw Error("network: " + p.info().identifier + " '" + pid + "' has no inport '" + port +
                "' (inports: " + joinList(identifiersOf(p.inports())) + ")");
}

Property& Network::property(const std::string& path) const {
    const auto [pid, name] = splitDotted(path, "network: property");
    try {
        return *get(pid).property(name);
    } catch (const Error& e) {
        throw Error(std::string("network: ") + e.what());  // the processor's message
    }
}

void Network::connect(OutportBase& from, InportBase& to) {
    if (!to.canConnectTo(from)) {
        throw Error("network: cannot connect '" + from.path() + "' (" + from.dataTypeName() +
                    ") to '" + to.path() + "' (" + to.dataTypeName() + "): data types differ");
    }
    if (from.owner() == to.owner()) {
        throw Error("network: cannot connect '" + from.path() + "' to '" + to.path() +
                    "': a processor cannot feed itself");
    }
    auto& ins = to.connections_;
    if (std::find(ins.begin(), ins.end(), &from) != ins.end()) {
        throw Error("network: '" + from.path() + "' is already connected to '" + to.path() + "'");
    }
    if (!to.isMulti() && !ins.empty()) {
        throw Error("network: inport '" + to.path() +
                    "' takes one connection and is already fed by '" + ins.front()->path() + "'");
    }
    ins.push_back(&from);
    from.connections_.push_back(&to);
    connections_.push_back({&from, &to});
    to.owner()->invalidate(InvalidationLevel::Output);
    ++revision_;
}

void Network::connect(const std::string& from, const std::string& to) {
    connect(outport(from), inport(to));
}

void Network::disconnect(OutportBase& from, InportBase& to) {
    const auto before = connections_.size();
    std::erase_if(connections_,
                  [&](const Connection& c) { return c.from == &from && c.to == &to; });
    if (connections_.size() == before) {
        throw Error("network: '" + from.path() + "' is not connected to '" + to.path() + "'");
    }
    std::erase(to.connections_, &from);
    std::erase(from.connections_, &to);
    to.owner()->invalidate(InvalidationLevel::Output);
    ++revision_;
}

void Network::link(Property& from, Property& to) {
    if (&from == &to)
        throw Error("network: cannot link '" + from.path() + "' to itself");
    if (from.typeName() != to.typeName()) {
        throw Error("network: cannot link '" + from.path() + "' (" + from.typeName() + ") to '" +
                    to.path() + "' (" + to.typeName() + "): property types differ");
    }
    for (const auto& l : links_) {
        if (l.from == &from && l.to == &to) {
            throw Error("network: '" + from.path() + "' is already linked to '" + to.path() + "'");
        }
    }
    // A pair of links in both directions would bounce values back and forth; the guard stops
    // the copy once the target already holds the value.
    to.setJson(from.toJson(), to.path());
    const int observer = from.addObserver([&to](const Property& source) {
        const Json value = source.toJson();
        if (to.toJson() != value)
            to.setJson(value, to.path());
    });
    links_.push_back({&from, &to, observer});
}

void Network::link(const std::string& from, const std::string& to) {
    link(property(from), property(to));
}

void Network::unlink(Property& from, Property& to) {
    for (auto it = links_.begin(); it != links_.end(); ++it) {
        if (it->from == &from && it->to == &to) {
            from.removeObserver(it->observer);
            links_.erase(it);
            return;
        }
    }
    throw Error("network: '" + from.path() + "' is not linked to '" + to.path() + "'");
}

void Network::setEditorPosition(const std::string& identifier, glm::dvec2 position) {
    editorPositions_[identifier] = position;
}

ExecutionPlan Network::compile(const std::vector<std::string>& targets) const {
    // 1. Resolve the sinks the plan must serve.
    std::vector<Processor*> roots;
    if (targets.empty()) {
        for (const auto& p : processors_) {
            if (p->isSink())
                roots.push_back(p.get());
        }
    } else {
        for (const auto& id : targets)
            roots.push_back(&get(id));
    }

    // 2. Collect everything upstream, detecting cycles on the way (depth-first, colours).
    enum class Mark { None, Visiting, Done };
    std::map<const Processor*, Mark> marks;
    std::vector<Processor*> stack;
    std::vector<Processor*> postOrder;
    std::function<void(Processor*)> visit = [&](Processor* p) {
        Mark& mark = marks[p];
        if (mark == Mark::Done)
            return;
        if (mark == Mark::Visiting) {
            auto start = std::find(stack.begin(), stack.end(), p);
            std::vector<std::string> cycle;
            // The stack runs downstream -> upstream; print the cycle in data-flow order.
            for (auto it = stack.end(); it != start;)
                cycle.push_back((*--it)->identifier());
            cycle.push_back(cycle.front());
            throw Error("network: cycle through processors " + joinList(cycle, " -> "));
        }
        mark = Mark::Visiting;
        stack.push_back(p);
        for (const InportBase* in : p->inports()) {
            for (const OutportBase* out : in->connections())
                visit(out->owner());
        }
        for (Processor* before : p->runsAfter())
            visit(before);
        stack.pop_back();
        mark = Mark::Done;
        postOrder.push_back(p);
    };
    for (Processor* root : roots)
        visit(root);

    // 3. Validate: every required inport of a planned processor must be connected.
    for (Processor* p : postOrder) {
        for (const InportBase* in : p->inports()) {
            if (!in->isOptional() && !in->isConnected()) {
                throw Error("network: required inport '" + in->path() + "' (" + in->dataTypeName() +
                            ") of " + p->info().identifier + " is not connected");
            }
        }
    }

    // 4. Post-order of an upstream DFS is already topological (inputs first).
    return ExecutionPlan(*this, std::move(postOrder));
}

}  // namespace strata
