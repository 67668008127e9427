#include "workspace.h"

#include <fstream>
#include <sstream>

#include "error.h"
#include "network.h"
#include "output_file.h"
#include "processor_factory.h"
#include "strings.h"

namespace strata {
namespace {

// Throws errors prefixed with the workspace name, so every message names the file.
class Loader {
public:
    Loader(Network& network, const ProcessorFactory& factory, std::string sourceName)
        : network_(network), factory_(factory), source_(std::move(sourceName)) {}

    [[noreturn]] void fail(const std::string& where, const std::string& message) const {
        throw Error(source_ + ": " + (where.empty() ? "" : where + ": ") + message);
    }

    void expectKeys(const Json& object, const std::string& where,
                    const std::vector<std::string>& allowed) const {
        for (auto it = object.begin(); it != object.end(); ++it) {
            if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end()) {
                fail(where, "unknown key '" + it.key() + "'" + didYouMean(it.key(), allowed) +
                                " (allowed: " + joinList(allowed) + ")");
            }
        }
    }

    const Json& member(const Json& object, const std::string& key, const std::string& where,
                       bool (Json::*isType)() const noexcept, const char* expected) const {
        auto it = object.find(key);
        const std::string at = where.empty() ? key : where + "." + key;
        if (it == object.end())
            fail(where, "missing '" + key + "' (" + expected + ")");
        if (!((*it).*isType)())
            fail(at, std::string("expected ") + expected + ", got " + describeJsonValue(*it));
        return *it;
    }

    std::pair<std::string, std::string> endpointPair(const Json& entry,
                                                     const std::string& at) const {
        if (!entry.is_array() || entry.size() != 2 || !entry[0].is_string() ||
            !entry[1].is_string()) {
            fail(at, "expected [\"processor.name\", \"processor.name\"], got " +
                         describeJsonValue(entry));
        }
        return {entry[0].get<std::string>(), entry[1].get<std::string>()};
    }

    void load(const Json& root) {
        if (!root.is_object())
            fail("", "expected a JSON object at the top level");
        expectKeys(root, "",
                   {"strata", "processors", "connections", "links", "cameraPaths", "editor"});
        const Json& version =
            member(root, "strata", "", &Json::is_number_integer, "the format version, an integer");
        if (version.get<std::int64_t>() != Workspace::kVersion) {
            fail("strata", "unsupported format version " + version.dump() + " (this is version " +
                               std::to_string(Workspace::kVersion) + ")");
        }
        loadProcessors(member(root, "processors", "", &Json::is_array, "an array"));
        if (root.contains("connections")) {
            const Json& connections = member(root, "connections", "", &Json::is_array, "an array");
            for (std::size_t i = 0; i < connections.size(); ++i) {
                const std::string at = "connections[" + std::to_string(i) + "]";
                const auto [from, to] = endpointPair(connections[i], at);
                try {
                    network_.connect(from, to);
                } catch (const Error& e) {
                    fail(at, stripPrefix(e.what()));
                }
            }
        }
        if (root.contains("links")) {
            const Json& links = member(root, "links", "", &Json::is_array, "an array");
            for (std::size_t i = 0; i < links.size(); ++i) {
                const std::string at = "links[" + std::to_string(i) + "]";
                const auto [from, to] = endpointPair(links[i], at);
                try {
                    network_.link(from, to);
                } catch (const Error& e) {
                    fail(at, stripPrefix(e.what()));
                }
            }
        }
        if (root.contains("cameraPaths")) {
            loadCameraPaths(member(root, "cameraPaths", "", &Json::is_object, "an object"));
        }
        if (root.contains("editor"))
            loadEditor(member(root, "editor", "", &Json::is_object, "an object"));
    }

private:
    static std::string stripPrefix(const std::string& message) {
        const std::string prefix = "network: ";
        return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
    }

    void loadProcessors(const Json& processors) {
        for (std::size_t i = 0; i < processors.size(); ++i) {
            const Json& entry = processors[i];
            std::string at = "processors[" + std::to_string(i) + "]";
            if (!entry.is_object())
                fail(at, "expected an object, got " + describeJsonValue(entry));
            expectKeys(entry, at, {"id", "type", "properties"});
            const std::string id =
                member(entry, "id", at, &Json::is_string, "a string").get<std::string>();
            const std::string type =
                member(entry, "type", at, &Json::is_string, "a string").get<std::string>();
            try {
                Network::checkIdentifier(id);  // before the id becomes part of a message's path
            } catch (const Error& e) {
                fail(at + ".id", stripPrefix(e.what()));
            }
            at = "processors." + id;
            if (network_.find(id))
                fail(at, "duplicate processor id '" + id + "'");
            std::unique_ptr<Processor> processor;
            try {
                processor = factory_.create(type, id);
            } catch (const Error& e) {
                fail(at + ".type", e.what());
            }
            if (entry.contains("properties")) {
                const Json& properties =
                    member(entry, "properties", at, &Json::is_object, "an object");
                for (auto it = properties.begin(); it != properties.end(); ++it) {
                    const std::string where = at + ".properties." + it.key();
                    Property* property = processor->findProperty(it.key());
                    if (!property) {
                        std::vector<std::string> names;
                        for (const Property* p : processor->properties())
                            names.push_back(p->identifier());
                        fail(at + ".properties", type + " has no property '" + it.key() + "'" +
                                                     didYouMean(it.key(), names) +
                                                     " (properties: " + joinList(names) + ")");
                    }
                    try {
                        property->setJson(*it, where);
                    } catch (const Error& e) {
                        throw Error(source_ + ": " + e.what());
                    }
                }
            }
            try {
                processor->loaded(entry.contains("properties") ? entry["properties"]
                                                               : Json::object());
            } catch (const Error& e) {
                fail(at, e.what());
            }
            try {
                network_.add(std::move(processor));
            } catch (const Error& e) {
                fail(at, stripPrefix(e.what()));
            }
        }
    }

    // {"name": {"camera": "proc.camera", "frames": N, "keyframes": [camera, ...]}}: the shape is
    // checked here; the keyframes are read as cameras when a path is played.
    void loadCameraPaths(const Json& paths) {
        for (auto it = paths.begin(); it != paths.end(); ++it) {
            const std::string at = "cameraPaths." + it.key();
            if (!it->is_object())
                fail(at, "expected an object, got " + describeJsonValue(*it));
            expectKeys(*it, at, {"camera", "frames", "keyframes", "properties"});
            const std::string camera =
                member(*it, "camera", at, &Json::is_string, "a string").get<std::string>();
            try {
                network_.property(camera);
            } catch (const Error& e) {
                fail(at + ".camera", stripPrefix(e.what()));
            }
            const Json& frames = member(*it, "frames", at, &Json::is_number_integer, "an integer");
            if (frames.get<std::int64_t>() < 1 || frames.get<std::int64_t>() > 100000) {
                fail(at + ".frames", frames.dump() + " is out of range [1, 100000]");
            }
            const Json& keyframes = member(*it, "keyframes", at, &Json::is_array, "an array");
            if (keyframes.empty())
                fail(at + ".keyframes", "needs at least one camera");
            if (!it->contains("properties"))
                continue;
            // {"ID.PROPERTY": [one value per keyframe], ...}: other properties the path
            // animates with the camera (a series' time, an opacity); the values are checked
            // against their property when the path is played.
            const Json& properties = member(*it, "properties", at, &Json::is_object, "an object");
            for (auto p = properties.begin(); p != properties.end(); ++p) {
                const std::string pat = at + ".properties." + p.key();
                try {
                    network_.property(p.key());
                } catch (const Error& e) {
                    fail(pat, stripPrefix(e.what()));
                }
                if (!p->is_array() || p->size() != keyframes.size()) {
                    fail(pat, "expected an array of " + std::to_string(keyframes.size()) +
                                  " values, one per keyframe, got " + describeJsonValue(*p));
                }
            }
        }
        network_.setCameraPaths(paths);
    }

    void loadEditor(const Json& editor) {
        expectKeys(editor, "editor", {"positions"});
        if (!editor.contains("positions"))
            return;
        const Json& positions =
            member(editor, "positions", "editor", &Json::is_object, "an object");
        for (auto it = positions.begin(); it != positions.end(); ++it) {
            const std::string at = "editor.positions." + it.key();
            if (!network_.find(it.key()))
                fail(at, "no processor named '" + it.key() + "'");
            glm::dvec2 position;
            try {
                position = PropertyTraits<glm::dvec2>::fromJson(*it, at);
            } catch (const Error& e) {
                throw Error(source_ + ": " + e.what());  // the message starts with `at`
            }
            network_.setEditorPosition(it.key(), position);
        }
    }

    Network& network_;
    const ProcessorFactory& factory_;
    std::string source_;
};

}  // namespace

void Workspace::load(Network& network, const ProcessorFactory& factory,
                     const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw Error(file.string() + ": cannot open workspace file");
    std::stringstream text;
    text << in.rdbuf();
    const std::filesystem::path directory = file.parent_path().empty()
                                                ? std::filesystem::current_path()
                                                : std::filesystem::absolute(file.parent_path());
    loadFromString(network, factory, text.str(), file.string(), directory);
}

void Workspace::loadFromString(Network& network, const ProcessorFactory& factory,
                               const std::string& text, const std::string& sourceName,
                               const std::filesystem::path& directory) {
    if (!network.processors().empty()) {
        throw Error(sourceName + ": a workspace can only be loaded into an empty network");
    }
    const Json root = parseJsonDocument(text, sourceName);
    network.searchPath().setWorkspaceDirectory(directory);
    Loader(network, factory, sourceName).load(root);
}

namespace {

// A link target that holds its source's value is written by the source alone: loading the link
// copies the value again (links load after properties), so writing it twice would only make a
// one-value edit change two places in the file. Only a source that is no link's target counts: in
// a chain or a cycle of links the later targets are written, so no value rests on an omission.
bool followsLink(const Network& network, const Property& property) {
    const auto isTarget = [&](const Property* p) {
        for (const auto& l : network.links()) {
            if (l.to == p)
                return true;
        }
        return false;
    };
    for (const auto& l : network.links()) {
        if (l.to == &property && !isTarget(l.from) && l.from->toJson() == property.toJson())
            return true;
    }
    return false;
}

}  // namespace

Json Workspace::toJson(const Network& network) {
    Json root;
    root["strata"] = kVersion;
    Json processors = Json::array();
    for (const auto& p : network.processors()) {
        Json entry;
        entry["id"] = p->identifier();
        entry["type"] = p->info().identifier;
        Json properties = Json::object();
        for (const Property* property : p->properties()) {
            if (!property->isDefault() && !followsLink(network, *property))
                properties[property->identifier()] = property->toJson();
        }
        if (!properties.empty())
            entry["properties"] = std::move(properties);
        processors.push_back(std::move(entry));
    }
    root["processors"] = std::move(processors);
    Json connections = Json::array();
    for (const auto& c : network.connections())
        connections.push_back({c.from->path(), c.to->path()});
    root["connections"] = std::move(connections);
    Json links = Json::array();
    for (const auto& l : network.links())
        links.push_back({l.from->path(), l.to->path()});
    root["links"] = std::move(links);
    if (!network.cameraPaths().empty())
        root["cameraPaths"] = network.cameraPaths();
    if (!network.editorPositions().empty()) {
        Json positions = Json::object();
        // In processor order, so a saved file reads like the network.
        for (const auto& p : network.processors()) {
            auto it = network.editorPositions().find(p->identifier());
            if (it != network.editorPositions().end()) {
                positions[p->identifier()] = PropertyTraits<glm::dvec2>::toJson(it->second);
            }
        }
        root["editor"]["positions"] = std::move(positions);
    }
    return root;
}

std::string Workspace::toString(const Network& network) {
    return formatJson(toJson(network));
}

void Workspace::save(const Network& network, const std::filesystem::path& file) {
    writeOutputFile(file, toString(network));
}

void Workspace::applyAssignment(Network& network, const std::string& assignment) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos) {
        throw UsageError("--set '" + assignment + "': expected ID.PROPERTY=VALUE");
    }
    const std::string path = assignment.substr(0, equals);
    const std::string text = assignment.substr(equals + 1);
    Property* property = nullptr;
    try {
        property = &network.property(path);
    } catch (const Error& e) {
        throw UsageError(std::string("--set ") + path + ": " +
                         (std::string(e.what()).rfind("network: ", 0) == 0
                              ? std::string(e.what()).substr(9)
                              : std::string(e.what())));
    }
    // JSON when it is JSON (checked like a workspace: no duplicate keys, no 1e999, bounded
    // depth), else the text as a string.
    Json value = text;
    if (Json::accept(text)) {
        try {
            value = parseJsonDocument(text, "--set " + path);
        } catch (const Error& e) {
            throw UsageError(e.what());
        }
    }
    try {
        property->setJson(value, "--set " + path);
    } catch (const Error& e) {
        throw UsageError(e.what());
    }
}

}  // namespace strata
