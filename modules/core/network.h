#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>

#include "execution_plan.h"
#include "output_file.h"
#include "processor.h"
#include "search_path.h"

namespace strata {

struct Connection {
    OutportBase* from;
    InportBase* to;
};

// A property link keeps `to` equal to `from`: whenever `from` changes, its value is copied.
struct PropertyLink {
    Property* from;
    Property* to;
    int observer;
};

// The editable dataflow graph: processors, connections between their ports, and property links.
// compile() checks it and returns an immutable ExecutionPlan; any later edit makes that plan
// stale (running a stale plan is a logic error).
class Network {
public:
    Network();
    ~Network();
    Network(const Network&) = delete;
    Network& operator=(const Network&) = delete;

    // Takes ownership. Throws Error if the identifier is taken or not a valid name
    // (letters, digits, '_' and '-', not starting with a digit or '-').
    Processor& add(std::unique_ptr<Processor> processor);
    // Throws Error "network: invalid processor identifier ..." unless `id` is one (up to 128
    // letters, digits, '_' and '-', not starting with a digit or '-').
    static void checkIdentifier(const std::string& id);
    template <typename P, typename... Args>
    P& emplace(std::string identifier, Args&&... args) {
        auto processor = std::make_unique<P>(std::move(identifier), std::forward<Args>(args)...);
        P& ref = *processor;
        add(std::move(processor));
        return ref;
    }
    // Removes the processor with its connections and links.
    void remove(std::string_view identifier);

    Processor* find(std::string_view identifier) const;
    // Like find(), but throws Error (with close matches) when absent.
    Processor& get(std::string_view identifier) const;
    const std::vector<std::unique_ptr<Processor>>& processors() const { return processors_; }

    // Throws Error naming both ports and data types when they do not fit, or when a single
    // inport is already connected.
    void connect(OutportBase& from, InportBase& to);
    // "processor.port" on each side.
    void connect(const std::string& from, const std::string& to);
    void disconnect(OutportBase& from, InportBase& to);
    const std::vector<Connection>& connections() const { return connections_; }

    // "processor.property" on each side; both properties must have the same type.
    void link(Property& from, Property& to);
    void link(const std::string& from, const std::string& to);
    void unlink(Property& from, Property& to);
    const std::vector<PropertyLink>& links() const { return links_; }

    OutportBase& outport(const std::string& path) const;
    InportBase& inport(const std::string& path) const;
    Property& property(const std::string& path) const;

    SearchPath& searchPath() { return searchPath_; }
    const SearchPath& searchPath() const { return searchPath_; }
    // Where this network's writers may write (see OutputPlaces).
    OutputPlaces& outputPlaces() { return outputPlaces_; }
    const OutputPlaces& outputPlaces() const { return outputPlaces_; }

    // Node-editor positions, kept so workspaces round-trip; the engine ignores them.
    void setEditorPosition(const std::string& identifier, glm::dvec2 position);
    const std::map<std::string, glm::dvec2>& editorPositions() const { return editorPositions_; }

    // Named camera paths (workspace key "cameraPaths"), kept as JSON: the engine does not
    // interpret them; `strata run --path NAME` does.
    void setCameraPaths(Json paths) { cameraPaths_ = std::move(paths); }
    const Json& cameraPaths() const { return cameraPaths_; }

    // Increases with every structural edit (add, remove, connect, disconnect).
    std::uint64_t revision() const { return revision_; }

    // Checks the network and orders the processors that feed `targets` (identifiers; empty
    // means every sink). Throws Error on a cycle (naming the processors on it), a required
    // inport left unconnected, or an unknown target.
    ExecutionPlan compile(const std::vector<std::string>& targets = {}) const;

    // Graphviz DOT of the whole network.
    std::string toDot() const;

private:
    std::vector<std::unique_ptr<Processor>> processors_;
    std::vector<Connection> connections_;
    std::vector<PropertyLink> links_;
    std::map<std::string, glm::dvec2> editorPositions_;
    Json cameraPaths_ = Json::object();
    SearchPath searchPath_;
    OutputPlaces outputPlaces_;
    std::uint64_t revision_ = 0;
};

}  // namespace strata
