// Engine overhead: what the dataflow machinery costs when there is nothing to compute.
//   strata_bench_engine --benchmark_repetitions=10 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include "../tests/unit/test_processors.h"
#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"

namespace strata::test {
namespace {

// A chain source -> 98 filters -> sink: 100 processors.
void buildChain(Network& network, int length) {
    network.emplace<NumberSource>("p0");
    for (int i = 1; i < length - 1; ++i) {
        network.emplace<AddFilter>("p" + std::to_string(i));
        network.connect("p" + std::to_string(i - 1) + ".out", "p" + std::to_string(i) + ".in");
    }
    network.emplace<SumSink>("p" + std::to_string(length - 1));
    network.connect("p" + std::to_string(length - 2) + ".out",
                    "p" + std::to_string(length - 1) + ".in");
}

void BM_RunValidPlan(benchmark::State& state) {
    Network network;
    buildChain(network, static_cast<int>(state.range(0)));
    const ExecutionPlan plan = network.compile();
    plan.run();
    for (auto _ : state) {
        benchmark::DoNotOptimize(plan.run());
    }
    state.SetLabel(std::to_string(state.range(0)) + " processors, none invalid");
}
BENCHMARK(BM_RunValidPlan)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_RunPlanOneInvalidAtTheEnd(benchmark::State& state) {
    Network network;
    buildChain(network, 100);
    const ExecutionPlan plan = network.compile();
    plan.run();
    auto& sink = static_cast<SumSink&>(network.get("p99"));
    double scale = 1;
    for (auto _ : state) {
        scale = scale == 1 ? 2 : 1;
        sink.scale_.set(scale);
        benchmark::DoNotOptimize(plan.run());
    }
}
BENCHMARK(BM_RunPlanOneInvalidAtTheEnd)->Unit(benchmark::kMicrosecond);

void BM_Compile(benchmark::State& state) {
    Network network;
    buildChain(network, 100);
    for (auto _ : state) {
        benchmark::DoNotOptimize(network.compile());
    }
}
BENCHMARK(BM_Compile)->Unit(benchmark::kMicrosecond);

void BM_WorkspaceLoad(benchmark::State& state) {
    ProcessorFactory factory;
    factory.registerProcessor<NumberSource>();
    factory.registerProcessor<AddFilter>();
    factory.registerProcessor<SumSink>();
    Network source;
    buildChain(source, 100);
    static_cast<AddFilter&>(source.get("p5")).offset_.set(2.0);
    const std::string text = Workspace::toString(source);
    for (auto _ : state) {
        Network network;
        Workspace::loadFromString(network, factory, text, "bench", ".");
        benchmark::DoNotOptimize(network.processors().size());
    }
    state.SetLabel("100 processors, " + std::to_string(text.size()) + " bytes");
}
BENCHMARK(BM_WorkspaceLoad)->Unit(benchmark::kMicrosecond);

void BM_WorkspaceSave(benchmark::State& state) {
    Network network;
    buildChain(network, 100);
    for (auto _ : state) {
        benchmark::DoNotOptimize(Workspace::toString(network));
    }
}
BENCHMARK(BM_WorkspaceSave)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace strata::test

BENCHMARK_MAIN();
