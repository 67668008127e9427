// The layered A-buffer (the paper's layered 2D texture): maxDepth layers, layer k holding the
// k-th fragment of every pixel, and a count per pixel. A texture array rather than a storage
// buffer escapes the storage-block size limit (800 x 800 x 128 layers x 8 bytes exceeds it on
// many drivers). A pixel with more than maxDepth fragments under the `nearest` policy makes the
// frame be captured again into a linked list sized to the counted total, whose resolve keeps
// the nearest maxDepth per pixel. GLSL: glsl/abuffer/layouts/layered.glsl.
#include "core/error.h"
#include "gl/capabilities.h"
#include "glsl/util/bindings.h"
#include "render/abuffer.h"

namespace strata {
namespace {

class LayeredStorage : public ABuffer {
public:
    std::string_view layout() const override { return "layered"; }
    std::vector<gl::ShaderDefine> defines() const override {
        return {{"STRATA_LAYOUT_FILE", "\"abuffer/layouts/layered.glsl\""},
                {"STRATA_MAX_DEPTH", std::to_string(maxDepth)}};
    }
    void bind() const override {
        counters.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_COUNTERS);
        counts.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_COUNTS);
        if (layers)
            layers->bindImage(STRATA_IMAGE_ABUFFER_LAYERS, GL_READ_WRITE);
    }
    std::size_t layerBytes() const {
        return layers ? std::size_t(layers->width()) * layers->height() * layers->depth() * 8 : 0;
    }
    std::size_t bytesAllocated() const override {
        return counters.size() + counts.size() + layerBytes();
    }
    std::size_t bytesUsed() const override { return counts.size() + std::size_t(fragments) * 8; }

    int maxDepth = 64;
    gl::Buffer counts;                      // uint per pixel: fragments, also those not stored
    std::shared_ptr<gl::Texture3D> layers;  // RG32UI 2D array, one layer per slot
};

class LayeredLayout : public ABufferLayout {
public:
    explicit LayeredLayout(const ABufferSettings& settings) : maxDepth_(settings.get("maxDepth")) {}
    std::string_view name() const override { return "layered"; }
    std::vector<gl::ShaderDefine> defines() const override {
        LayeredStorage s;
        s.maxDepth = maxDepth_;
        return s.defines();
    }
    void release() override {
        kept_.reset();
        if (fallback_)
            fallback_->release();
    }

    std::shared_ptr<const ABuffer> capture(const CaptureFrame& frame) override {
        const glm::ivec2 size = frame.size;
        const std::size_t pixels = static_cast<std::size_t>(size.x) * size.y;
        const int maxDepth = maxDepth_;
        const int maxLayers = gl::queryCapabilities().maxArrayTextureLayers;
        if (maxDepth > maxLayers) {
            throw Error("FragmentCollector: maxDepth " + std::to_string(maxDepth) +
                        " is more than the GPU's " + std::to_string(maxLayers) +
                        " texture array layers");
        }
        const auto* upstream = dynamic_cast<const LayeredStorage*>(frame.upstream);
        if (frame.upstream && !upstream)
            throw Error("FragmentCollector: the upstream A-buffer is not a layered one");
        const auto storage = reusable(kept_, frame);
        storage->maxDepth = maxDepth;
        storage->capacity = static_cast<std::uint32_t>(pixels * std::size_t(maxDepth));
        GpuAllocations& alloc = *frame.allocations;
        alloc.ensureWords(storage->counters, STRATA_COUNTER_WORDS, 0);
        alloc.ensureWords(storage->counts, pixels, 0);
        // Slots past a pixel's count are never read, so the layers need no clearing.
        if (!storage->layers) {
            storage->layers = std::make_shared<gl::Texture3D>(size.x, size.y, maxDepth, GL_RG32UI,
                                                              1, GL_TEXTURE_2D_ARRAY);
            alloc.add(storage->layerBytes());
        }
        frame.timers->begin("capture");
        if (upstream) {
            copyBuffer(upstream->counts, storage->counts, pixels * 4);
            glCopyImageSubData(upstream->layers->id(), GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0,
                               storage->layers->id(), GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0, size.x,
                               size.y, maxDepth);
        }
        frame.draw(*storage, false);
        frame.timers->end();
        const auto counters = readCounters(storage->counters);
        const auto counts = storage->counts.download<std::uint32_t>();
        std::uint64_t total = 0, stored = 0;
        for (std::uint32_t c : counts) {
            total += c;
            stored += std::min<std::uint32_t>(c, std::uint32_t(maxDepth));
        }
        storage->fragments = stored;
        Json& stats = *frame.stats;
        if (counters[STRATA_COUNTER_DROPPED] > 0) {
            stats["layeredDropped"] = counters[STRATA_COUNTER_DROPPED];
            if (frame.overflow == OverflowPolicy::Nearest) {
                // Keep the nearest maxDepth per pixel exactly: capture this frame again into
                // a linked list sized to the counted total.
                stats["fallback"] = "linkedList";
                if (!fallback_)
                    fallback_ = ABufferLayouts::create("linkedList", ABufferSettings{});
                CaptureFrame again = frame;
                again.expectedFragments = total;
                again.fragmentsPerPixel = 0.0;  // sized for the count alone
                auto list = std::const_pointer_cast<ABuffer>(fallback_->capture(again));
                list->perPixelLimit = static_cast<std::uint32_t>(maxDepth);
                return list;
            }
        }
        return storage;
    }

private:
    int maxDepth_;
    std::shared_ptr<LayeredStorage> kept_;
    std::unique_ptr<ABufferLayout> fallback_;  // the linked list a frame that overflows goes to
};

}  // namespace

ABufferLayoutInfo layeredLayout() {
    return {
        "layered",
        "maxDepth layers per pixel",
        [](const ABufferSettings& s) { return std::make_unique<LayeredLayout>(s); },
        {{"maxDepth", "Max depth", 64, 1, 1024, "Fragments per pixel the layered layout holds"}}};
}

}  // namespace strata
