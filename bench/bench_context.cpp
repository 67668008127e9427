// Headless OpenGL context creation (EGL), and the first shader compile on it.
//   strata_bench_context --benchmark_repetitions=10 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include "core/processor_factory.h"
#include "gl/context.h"
#include "gl/shader.h"
#include "hybrid/hybrid_module.h"
#include "render/abuffer.h"

namespace strata {
namespace {

void BM_HeadlessContextCreation(benchmark::State& state) {
    for (auto _ : state) {
        auto context = gl::Context::createHeadless();
        benchmark::DoNotOptimize(context.get());
    }
}
BENCHMARK(BM_HeadlessContextCreation)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_ResolveShaderCompile(benchmark::State& state) {
    ProcessorFactory factory;
    registerHybridModule(factory);  // adds glsl/ to the shader path
    auto context = gl::Context::createHeadless();
    for (auto _ : state) {
        // The paged-list variant of the resolve, as a default FragmentCollector needs it.
        auto defines = ABufferLayouts::create("pagedList", ABufferSettings{})->defines();
        defines.insert(defines.end(), {{"STRATA_MAX_FRAGMENTS", "128"},
                                       {"STRATA_OVERFLOW", "0"},
                                       {"STRATA_SORT", "1"},
                                       {"STRATA_INSERTION_SORT_MAX", "16"}});
        benchmark::DoNotOptimize(gl::Program::compute("abuffer/resolve.comp", defines).id());
    }
}
BENCHMARK(BM_ResolveShaderCompile)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
}  // namespace strata

BENCHMARK_MAIN();
