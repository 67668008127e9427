// The counted A-buffer: a count pass, an exclusive prefix sum of the per-pixel counts, then a
// store pass into contiguous per-pixel runs: exactly the memory the fragments need, for a
// second geometry pass. GLSL: glsl/abuffer/layouts/counted.glsl (store and gather),
// glsl/abuffer/prefix_sum.comp and relocate.comp (appending).
#include "glsl/util/bindings.h"
#include "render/abuffer.h"

namespace strata {
namespace {

class CountedStorage : public ABuffer {
public:
    std::string_view layout() const override { return "counted"; }
    std::vector<gl::ShaderDefine> defines() const override {
        return {{"STRATA_LAYOUT_FILE", "\"abuffer/layouts/counted.glsl\""}};
    }
    void bind() const override {
        counters.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_COUNTERS);
        counts.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_COUNTS);
        offsets.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_OFFSETS);
        if (storage.size())  // not before the count pass of the first frame
            storage.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_FRAGMENTS);
    }
    std::size_t bytesAllocated() const override {
        return counters.size() + counts.size() + offsets.size() + storage.size();
    }
    std::size_t bytesUsed() const override {
        return counts.size() + offsets.size() + std::size_t(fragments) * 8;
    }

    gl::Buffer counts;   // uint per pixel
    gl::Buffer offsets;  // uint per pixel: where the pixel's run ends (after the store pass)
    gl::Buffer storage;  // the fragments, run after run
};

class CountedLayout : public ABufferLayout {
public:
    CountedLayout()
        : prefixSum_(gl::Program::compute("abuffer/prefix_sum.comp")),
          relocate_(gl::Program::compute("abuffer/relocate.comp")) {}
    std::string_view name() const override { return "counted"; }
    std::vector<gl::ShaderDefine> defines() const override { return CountedStorage().defines(); }
    void release() override { kept_.reset(); }

    std::shared_ptr<const ABuffer> capture(const CaptureFrame& frame) override {
        const std::size_t pixels = static_cast<std::size_t>(frame.size.x) * frame.size.y;
        const auto* upstream = dynamic_cast<const CountedStorage*>(frame.upstream);
        if (frame.upstream && !upstream)
            throw Error("FragmentCollector: the upstream A-buffer is not a counted one");
        const auto storage = reusable(kept_, frame);
        GpuAllocations& alloc = *frame.allocations;
        gl::GpuTimers& timers = *frame.timers;
        alloc.ensureWords(storage->counters, STRATA_COUNTER_WORDS, 0);
        alloc.ensureWords(storage->counts, pixels, 0);
        alloc.ensureWords(storage->offsets, pixels, 0);
        if (upstream)
            copyBuffer(upstream->counts, storage->counts, pixels * 4);
        timers.begin("count");
        frame.draw(*storage, true);
        timers.end();
        timers.begin("prefixSum");
        storage->bind();
        prefixSum_.use();
        prefixSum_.set("count", static_cast<unsigned>(pixels));
        prefixSum_.dispatch(glm::uvec3(1, 1, 1));
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
        const auto counters = readCounters(storage->counters);
        storage->capacity = counters[STRATA_COUNTER_FRAGMENTS];
        checkStorageBlock(name(), std::size_t(storage->capacity) * 8);
        // Exact counts change from frame to frame: grow with a quarter of headroom, shrink
        // only below a quarter, so that an orbit keeps one allocation. checkStorageBlock made
        // sure that `needed` fits in one storage block; the headroom may not.
        const std::size_t needed = std::max<std::size_t>(storage->capacity, 1) * 8;
        const std::size_t held = storage->storage.size();
        if (held < needed || held / 4 > needed)
            alloc.ensureBytes(storage->storage,
                              std::min(needed + needed / 4, maxStorageBlockBytes()));
        timers.end();
        if (upstream) {
            timers.begin("relocate");
            // Move the upstream runs to the front of the new runs; offsets then point past them.
            storage->bind();
            upstream->counts.bindBase(GL_SHADER_STORAGE_BUFFER,
                                      STRATA_BINDING_ABUFFER_UPSTREAM_COUNTS);
            upstream->offsets.bindBase(GL_SHADER_STORAGE_BUFFER,
                                       STRATA_BINDING_ABUFFER_UPSTREAM_OFFSETS);
            upstream->storage.bindBase(GL_SHADER_STORAGE_BUFFER,
                                       STRATA_BINDING_ABUFFER_UPSTREAM_FRAGMENTS);
            relocate_.use();
            relocate_.set("count", static_cast<unsigned>(pixels));
            relocate_.dispatchCovering(glm::uvec3(static_cast<unsigned>(pixels), 1, 1));
            glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
            timers.end();
        }
        timers.begin("store");
        frame.draw(*storage, false);
        timers.end();
        storage->fragments = storage->capacity;
        return storage;
    }

private:
    gl::Program prefixSum_;
    gl::Program relocate_;
    std::shared_ptr<CountedStorage> kept_;
};

}  // namespace

ABufferLayoutInfo countedLayout() {
    return {"counted", "count pass + prefix sum, exact memory",
            [](const ABufferSettings&) { return std::make_unique<CountedLayout>(); }};
}

}  // namespace strata
