#include <gtest/gtest.h>

#include "core/network.h"
#include "test_processors.h"

namespace strata::test {
namespace {

// source -> filter -> sink, plus an unused source feeding nothing.
struct Chain {
    Network network;
    NumberSource& source = network.emplace<NumberSource>("source");
    AddFilter& filter = network.emplace<AddFilter>("filter");
    SumSink& sink = network.emplace<SumSink>("sink");
    NumberSource& unused = network.emplace<NumberSource>("unused");
    Chain() {
        network.connect("source.out", "filter.in");
        network.connect("filter.out", "sink.in");
    }
};

TEST(ExecutionPlan, RunsEachProcessorOnceThenNothing) {
    Chain c;
    const ExecutionPlan plan = c.network.compile();
    ASSERT_EQ(plan.order().size(), 3u);
    EXPECT_EQ(plan.order()[0], &c.source);
    EXPECT_EQ(plan.order()[2], &c.sink);
    const RunStatistics first = plan.run();
    EXPECT_EQ(first.ran.size(), 3u);
    EXPECT_DOUBLE_EQ(c.sink.result, 1.0);
    const RunStatistics second = plan.run();
    EXPECT_TRUE(second.ran.empty());
    EXPECT_EQ(c.source.calls, 1);
    EXPECT_EQ(c.filter.calls, 1);
    EXPECT_EQ(c.sink.calls, 1);
}

TEST(ExecutionPlan, ARunControlIsToldEachProcessorAndStopsBetweenThem) {
    Chain c;
    const ExecutionPlan plan = c.network.compile();
    std::vector<std::string> told;
    RunControl control;
    control.starting = [&](const Processor& p, std::size_t index, std::size_t count) {
        told.push_back(p.identifier() + " " + std::to_string(index) + "/" + std::to_string(count));
    };
    // Stop before the third processor: the first two keep their results.
    control.cancelled = [&] { return told.size() == 2; };
    try {
        plan.run(control);
        FAIL() << "the run was not cancelled";
    } catch (const RunCancelled& e) {
        EXPECT_STREQ(e.what(), "the run was cancelled before processor 'sink' (SumSink)");
    }
    EXPECT_EQ(told, (std::vector<std::string>{"source 1/3", "filter 2/3"}));
    EXPECT_TRUE(c.source.isValid());
    EXPECT_TRUE(c.filter.isValid());
    EXPECT_FALSE(c.sink.isValid());
    // The next run goes on from there: only the sink runs.
    told.clear();
    control.cancelled = nullptr;
    const RunStatistics rest = plan.run(control);
    ASSERT_EQ(rest.ran.size(), 1u);
    EXPECT_EQ(rest.ran[0].identifier, "sink");
    EXPECT_EQ(told, (std::vector<std::string>{"sink 1/1"}));
    EXPECT_EQ(c.source.calls, 1);
    EXPECT_DOUBLE_EQ(c.sink.result, 1.0);
}

TEST(ExecutionPlan, ProcessorNoSinkNeedsIsNotRun) {
    Chain c;
    c.network.compile().run();
    EXPECT_EQ(c.unused.calls, 0);
    EXPECT_EQ(c.unused.resourceCalls, 0);
}

TEST(ExecutionPlan, DownstreamChangeDoesNotRerunUpstream) {
    // The camera lives on the FragmentCollector: changing it must not re-run the sources
    // (iso-surfaces, LIC) upstream. Same situation with a sink property here.
    Chain c;
    const ExecutionPlan plan = c.network.compile();
    plan.run();
    c.sink.scale_.set(2.0);
    const RunStatistics stats = plan.run();
    EXPECT_FALSE(stats.didRun("source"));
    EXPECT_FALSE(stats.didRun("filter"));
    EXPECT_TRUE(stats.didRun("sink"));
    EXPECT_DOUBLE_EQ(c.sink.result, 2.0);
}

TEST(ExecutionPlan, UpstreamChangeRerunsEverythingDownstream) {
    Chain c;
    const ExecutionPlan plan = c.network.compile();
    plan.run();
    c.filter.offset_.set(3.0);
    const RunStatistics stats = plan.run();
    EXPECT_FALSE(stats.didRun("source"));
    EXPECT_TRUE(stats.didRun("filter"));
    EXPECT_TRUE(stats.didRun("sink"));
    EXPECT_DOUBLE_EQ(c.sink.result, 4.0);
}

TEST(ExecutionPlan, SettingTheSameValueInvalidatesNothing) {
    Chain c;
    const ExecutionPlan plan = c.network.compile();
    plan.run();
    c.source.value_.set(1.0);
    EXPECT_TRUE(plan.run().ran.empty());
}

TEST(ExecutionPlan, InvalidationLevels) {
    Chain c;
    const ExecutionPlan plan = c.network.compile();
    plan.run();
    EXPECT_EQ(c.source.resourceCalls, 1);
    c.source.value_.set(5.0);  // Output level: process again, resources stay
    plan.run();
    EXPECT_EQ(c.source.calls, 2);
    EXPECT_EQ(c.source.resourceCalls, 1);
    c.source.shaderLike_.set(2);  // Resources level: rebuild, then process
    plan.run();
    EXPECT_EQ(c.source.calls, 3);
    EXPECT_EQ(c.source.resourceCalls, 2);
}

TEST(ExecutionPlan, TargetsLimitThePlan) {
    Chain c;
    const ExecutionPlan plan = c.network.compile({"filter"});
    ASSERT_EQ(plan.order().size(), 2u);
    plan.run();
    EXPECT_EQ(c.sink.calls, 0);
    EXPECT_THROW(c.network.compile({"nope"}), Error);
}

TEST(ExecutionPlan, FailureIsRethrownWithTheProcessor) {
    Chain c;
    c.source.fail = true;
    try {
        c.network.compile().run();
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "processor 'source' (NumberSource) failed: NumberSource: told to fail");
    }
    EXPECT_EQ(c.filter.calls, 0);
    // Fixing the cause lets the next run go through.
    c.source.fail = false;
    c.network.compile().run();
    EXPECT_DOUBLE_EQ(c.sink.result, 1.0);
}

TEST(ExecutionPlan, StatisticsAsJson) {
    Chain c;
    const Json j = c.network.compile().run().toJson();
    ASSERT_EQ(j["ran"].size(), 3u);
    EXPECT_EQ(j["ran"][0]["id"], "source");
    EXPECT_EQ(j["ran"][0]["type"], "NumberSource");
    EXPECT_TRUE(j["ran"][0]["milliseconds"].is_number_float());  // reported, not judged
}

TEST(Network, CycleIsReportedWithItsProcessors) {
    Network n;
    n.emplace<AddFilter>("a");
    n.emplace<AddFilter>("b");
    n.emplace<SumSink>("sink");
    n.connect("a.out", "b.in");
    n.connect("b.out", "a.in");
    n.connect("b.out", "sink.in");
    try {
        n.compile();
        FAIL() << "expected a cycle error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "network: cycle through processors a -> b -> a");
    }
}

TEST(Network, MissingRequiredInput) {
    Network n;
    n.emplace<AddFilter>("filter");
    n.emplace<SumSink>("sink");
    n.connect("filter.out", "sink.in");
    try {
        n.compile();
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "network: required inport 'filter.in' (Number) of AddFilter is not connected");
    }
}

TEST(Network, IncompatibleConnectionNamesBothPortsAndTypes) {
    Network n;
    n.emplace<NumberSource>("source");
    n.emplace<TextSink>("text");
    try {
        n.connect("source.out", "text.in");
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "network: cannot connect 'source.out' (Number) to 'text.in' (Text): data "
                     "types differ");
    }
}

TEST(Network, SingleInportTakesOneConnection) {
    Chain c;
    EXPECT_THROW(c.network.connect("unused.out", "filter.in"), Error);
    EXPECT_NO_THROW(c.network.connect("unused.out", "sink.in"));      // multi-inport
    EXPECT_THROW(c.network.connect("unused.out", "sink.in"), Error);  // twice
}

TEST(Network, UnknownNamesSuggestCloseMatches) {
    Chain c;
    try {
        c.network.connect("sorce.out", "filter.in");
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "network: no processor named 'sorce' (did you mean: source?)");
    }
    try {
        c.network.connect("source.output", "filter.in");
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "network: NumberSource 'source' has no outport 'output' (outports: out)");
    }
}

// A typo in C++ is an error with the close matches, not a null pointer to dereference; the
// nullable lookup is findProperty.
TEST(Processor, PropertyThrowsOnATypoAndFindPropertyReturnsNull) {
    Chain c;
    Processor& source = c.network.get("source");
    EXPECT_EQ(source.property("value"), source.findProperty("value"));
    EXPECT_NE(source.property("value"), nullptr);
    EXPECT_EQ(source.findProperty("valeu"), nullptr);
    try {
        source.property("valeu");
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "NumberSource 'source' has no property 'valeu' (did you mean: value?) "
                     "(properties: value, variant)");
    }
    try {
        c.network.property("source.valeu");
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "network: NumberSource 'source' has no property 'valeu' (did you mean: "
                     "value?) (properties: value, variant)");
    }
}

TEST(Network, DuplicateAndInvalidIdentifiers) {
    Network n;
    n.emplace<NumberSource>("a");
    EXPECT_THROW(n.emplace<NumberSource>("a"), Error);
    EXPECT_THROW(n.emplace<NumberSource>("has.dot"), Error);
    EXPECT_THROW(n.emplace<NumberSource>("1abc"), Error);
}

TEST(Network, RemoveDisconnectsAndUnlinks) {
    Chain c;
    c.network.link("source.value", "unused.value");
    c.network.remove("filter");
    EXPECT_EQ(c.network.connections().size(), 0u);
    EXPECT_FALSE(c.sink.in_.isConnected());
    c.network.remove("unused");
    EXPECT_TRUE(c.network.links().empty());
    c.source.value_.set(7.0);  // the removed link's observer must be gone
    EXPECT_EQ(c.network.processors().size(), 2u);
}

TEST(Network, PropertyLinksCopyAndInvalidate) {
    Chain c;
    const ExecutionPlan plan = c.network.compile();
    plan.run();
    c.network.link("filter.offset", "source.value");  // source.value follows filter.offset
    c.filter.offset_.set(10.0);
    EXPECT_DOUBLE_EQ(c.source.value_.get(), 10.0);
    const RunStatistics stats = plan.run();
    EXPECT_TRUE(stats.didRun("source"));
    EXPECT_DOUBLE_EQ(c.sink.result, 20.0);
    EXPECT_THROW(c.network.link("source.variant", "filter.offset"), Error);  // int vs float
}

TEST(Network, LinksBothWaysDoNotLoop) {
    Chain c;
    c.network.link("source.value", "unused.value");
    c.network.link("unused.value", "source.value");
    c.source.value_.set(3.0);
    EXPECT_DOUBLE_EQ(c.unused.value_.get(), 3.0);
    c.unused.value_.set(4.0);
    EXPECT_DOUBLE_EQ(c.source.value_.get(), 4.0);
}

TEST(Network, DotDump) {
    Chain c;
    const std::string dot = c.network.toDot();
    EXPECT_NE(dot.find("\"source\" -> \"filter\""), std::string::npos);
    EXPECT_NE(dot.find("digraph network"), std::string::npos);
    const std::string planDot = c.network.compile().toDot();
    EXPECT_NE(planDot.find("1. source"), std::string::npos);
    EXPECT_EQ(planDot.find("unused"), std::string::npos);
}

}  // namespace
}  // namespace strata::test
