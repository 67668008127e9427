#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "test_processors.h"

namespace strata::test {
namespace {

ProcessorFactory testFactory() {
    ProcessorFactory f;
    f.registerProcessor<NumberSource>();
    f.registerProcessor<AddFilter>();
    f.registerProcessor<SumSink>();
    f.registerProcessor<TextSink>();
    return f;
}

const char* kWorkspace = R"({
  "strata": 1,
  "processors": [
    {"id": "a", "type": "NumberSource", "properties": {"value": 2.5}},
    {"id": "f", "type": "AddFilter", "properties": {"offset": 0.1}},
    {"id": "b", "type": "NumberSource"},
    {"id": "sink", "type": "SumSink"}
  ],
  "connections": [["a.out", "f.in"], ["f.out", "sink.in"], ["b.out", "sink.in"]],
  "links": [["a.value", "b.value"]],
  "cameraPaths": {"spin": {"camera": "a.value", "frames": 10, "keyframes": [{"from": [0, 0, 5]}]}},
  "editor": {"positions": {"a": [0, 0], "sink": [10.5, 120]}}
})";

Network& load(Network& n, const std::string& text, const std::string& name = "w.json") {
    Workspace::loadFromString(n, testFactory(), text, name, ".");
    return n;
}

std::string errorOf(const std::string& text) {
    Network n;
    try {
        load(n, text);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Workspace, LoadsAndRuns) {
    Network n;
    load(n, kWorkspace);
    EXPECT_EQ(n.processors().size(), 4u);
    n.compile().run();
    auto& sink = static_cast<SumSink&>(n.get("sink"));
    EXPECT_DOUBLE_EQ(sink.result, 2.6 + 2.5);  // b follows a through the link
    EXPECT_EQ(n.editorPositions().at("sink"), glm::dvec2(10.5, 120));
}

TEST(Workspace, SaveLoadSaveIsByteIdentical) {
    Network first;
    load(first, kWorkspace);
    const std::string saved = Workspace::toString(first);
    Network second;
    load(second, saved);
    EXPECT_EQ(Workspace::toString(second), saved);
}

TEST(Workspace, SavesOnlyNonDefaultProperties) {
    Network n;
    load(n, kWorkspace);
    const Json j = Workspace::toJson(n);
    EXPECT_EQ(j["processors"][0]["properties"], Json({{"value", 2.5}}));
    EXPECT_FALSE(j["processors"][3].contains("properties"));
    // b's value came from the link, which loading copies again: written once, by the source.
    EXPECT_FALSE(j["processors"][2].contains("properties"));
}

TEST(Workspace, LinkTargetsAreWrittenOnlyWhereTheLinkDoesNotGiveThem) {
    Network n;
    load(n, kWorkspace);
    n.link("b.value", "f.offset");  // a chain a -> b -> f: f's source is itself a target
    Json j = Workspace::toJson(n);
    EXPECT_FALSE(j["processors"][2].contains("properties"));
    EXPECT_EQ(j["processors"][1]["properties"]["offset"], 2.5);
    Network back;
    load(back, Workspace::toString(n));
    EXPECT_EQ(Workspace::toString(back), Workspace::toString(n));
    EXPECT_DOUBLE_EQ(back.property("f.offset").toJson().get<double>(), 2.5);
    // A target moved away from its source after linking keeps its own value in the file.
    n.property("b.value").setJson(7.0, "b.value");
    j = Workspace::toJson(n);
    EXPECT_EQ(j["processors"][2]["properties"]["value"], 7.0);
}

TEST(Workspace, SaveToFileIsAtomicAndReadable) {
    const auto dir = std::filesystem::temp_directory_path() / "strata_ws_test";
    std::filesystem::create_directories(dir);
    Network n;
    load(n, kWorkspace);
    Workspace::save(n, dir / "saved.json");
    Network back;
    Workspace::load(back, testFactory(), dir / "saved.json");
    EXPECT_EQ(Workspace::toString(back), Workspace::toString(n));
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        EXPECT_EQ(entry.path().filename(), "saved.json") << "left behind: " << entry.path();
    }
    std::filesystem::remove_all(dir);
}

struct BadWorkspace {
    const char* name;
    std::string text;
    std::string message;
};

class WorkspaceErrors : public ::testing::TestWithParam<BadWorkspace> {};

TEST_P(WorkspaceErrors, MessageText) {
    EXPECT_EQ(errorOf(GetParam().text), GetParam().message);
}

std::string with(const std::string& processors, const std::string& rest = "") {
    return R"({"strata": 1, "processors": [)" + processors + "]" + rest + "}";
}

INSTANTIATE_TEST_SUITE_P(
    Workspace, WorkspaceErrors,
    ::testing::Values(
        BadWorkspace{"MalformedJson", "{\n  \"strata\": 1,\n  \"processors\": [,]\n}",
                     "w.json: malformed JSON at line 3, column 18: syntax error while parsing "
                     "value - unexpected ','; expected '[', '{', or a literal (in processors)"},
        BadWorkspace{"NotAnObject", "[1]", "w.json: expected a JSON object at the top level"},
        BadWorkspace{"MissingVersion", R"({"processors": []})",
                     "w.json: missing 'strata' (the format version, an integer)"},
        BadWorkspace{"WrongVersion", R"({"strata": 7, "processors": []})",
                     "w.json: strata: unsupported format version 7 (this is version 1)"},
        BadWorkspace{"UnknownTopLevelKey", R"({"strata": 1, "procesors": []})",
                     "w.json: unknown key 'procesors' (did you mean: processors?) (allowed: "
                     "strata, processors, connections, links, cameraPaths, editor)"},
        BadWorkspace{"UnknownType", with(R"({"id": "a", "type": "NumberSorce"})"),
                     "w.json: processors.a.type: unknown processor type 'NumberSorce' (did you "
                     "mean: NumberSource?) (is its module loaded? --module FILE or "
                     "STRATA_MODULE_PATH)"},
        BadWorkspace{"UnknownProperty",
                     with(R"({"id": "a", "type": "NumberSource", "properties": {"valeu": 1}})"),
                     "w.json: processors.a.properties: NumberSource has no property 'valeu' "
                     "(did you mean: value?) (properties: value, variant)"},
        BadWorkspace{"WrongValueType",
                     with(R"({"id": "a", "type": "NumberSource", "properties": {"value": "x"}})"),
                     "w.json: processors.a.properties.value: expected a number, got string \"x\""},
        BadWorkspace{"OutOfRange",
                     with(R"({"id": "a", "type": "NumberSource", "properties": {"variant": 11}})"),
                     "w.json: processors.a.properties.variant: 11 is out of range [0, 10]"},
        BadWorkspace{"MissingId", with(R"({"type": "NumberSource"})"),
                     "w.json: processors[0]: missing 'id' (a string)"},
        BadWorkspace{"DuplicateId",
                     with(R"({"id": "a", "type": "NumberSource"}, {"id": "a", "type": "SumSink"})"),
                     "w.json: processors.a: duplicate processor id 'a'"},
        BadWorkspace{"IncompatibleConnection",
                     with(R"({"id": "a", "type": "NumberSource"}, {"id": "t", "type": "TextSink"})",
                          R"(, "connections": [["a.out", "t.in"]])"),
                     "w.json: connections[0]: cannot connect 'a.out' (Number) to 't.in' (Text): "
                     "data types differ"},
        BadWorkspace{"UnknownPort",
                     with(R"({"id": "a", "type": "NumberSource"}, {"id": "s", "type": "SumSink"})",
                          R"(, "connections": [["a.output", "s.in"]])"),
                     "w.json: connections[0]: NumberSource 'a' has no outport 'output' "
                     "(outports: out)"},
        BadWorkspace{
            "BadConnectionShape",
            with(R"({"id": "a", "type": "NumberSource"})", R"(, "connections": [["a.out"]])"),
            "w.json: connections[0]: expected [\"processor.name\", \"processor.name\"], "
            "got array [\"a.out\"]"},
        BadWorkspace{
            "BadLink",
            with(R"({"id": "a", "type": "NumberSource"}, {"id": "f", "type": "AddFilter"})",
                 R"(, "links": [["a.variant", "f.offset"]])"),
            "w.json: links[0]: cannot link 'a.variant' (int) to 'f.offset' (float): "
            "property types differ"},
        BadWorkspace{
            "CameraPathUnknownProperty",
            with(R"({"id": "a", "type": "NumberSource"})",
                 R"(, "cameraPaths": {"p": {"camera": "a.cam", "frames": 2, "keyframes": [{}]}})"),
            "w.json: cameraPaths.p.camera: NumberSource 'a' has no property 'cam' (properties: "
            "value, variant)"},
        BadWorkspace{
            "CameraPathNoKeyframes",
            with(R"({"id": "a", "type": "NumberSource"})",
                 R"(, "cameraPaths": {"p": {"camera": "a.value", "frames": 2, "keyframes": []}})"),
            "w.json: cameraPaths.p.keyframes: needs at least one camera"},
        BadWorkspace{"EditorUnknownProcessor",
                     with(R"({"id": "a", "type": "NumberSource"})",
                          R"(, "editor": {"positions": {"b": [0, 0]}})"),
                     "w.json: editor.positions.b: no processor named 'b'"},
        BadWorkspace{"EditorBadPosition",
                     with(R"({"id": "a", "type": "NumberSource"})",
                          R"(, "editor": {"positions": {"a": "here"}})"),
                     "w.json: editor.positions.a: expected an array of 2 numbers, got string "
                     "\"here\""}),
    [](const auto& row) { return std::string(row.param.name); });

TEST(Workspace, CycleIsFoundAtCompile) {
    Network n;
    load(n, with(R"({"id": "a", "type": "AddFilter"}, {"id": "b", "type": "AddFilter"},
                   {"id": "s", "type": "SumSink"})",
                 R"(, "connections": [["a.out", "b.in"], ["b.out", "a.in"], ["b.out", "s.in"]])"));
    try {
        n.compile();
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "network: cycle through processors a -> b -> a");
    }
}

TEST(Workspace, FormatKeepsShortValuesOnOneLine) {
    Network n;
    load(n, kWorkspace);
    const std::string text = Workspace::toString(n);
    EXPECT_NE(text.find(R"({"id": "a", "type": "NumberSource", "properties": {"value": 2.5}})"),
              std::string::npos)
        << text;
}

TEST(Workspace, FuzzedInputNeverCrashes) {
    // Mutations of a valid workspace: truncations and byte flips. Each must load or throw Error,
    // nothing else.
    const std::string base = kWorkspace;
    std::uint32_t seed = 12345;
    auto next = [&] { return seed = seed * 1664525u + 1013904223u; };
    int errors = 0;
    for (int i = 0; i < 2000; ++i) {
        std::string text = base;
        const int kind = static_cast<int>(next() % 3);
        if (kind == 0) {
            text.resize(next() % base.size());
        } else {
            for (int k = 0; k < 1 + static_cast<int>(next() % 4); ++k) {
                text[next() % text.size()] = static_cast<char>(" {}[]\",:0a.-e"[next() % 13]);
            }
        }
        Network n;
        try {
            load(n, text);
            n.compile().run();
        } catch (const Error&) {
            ++errors;
        }
    }
    EXPECT_GT(errors, 100);
}

}  // namespace
}  // namespace strata::test
