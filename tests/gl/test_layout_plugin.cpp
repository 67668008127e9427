// An A-buffer layout from outside modules/render: a fixed number of slots per pixel in one
// storage buffer, with a count per pixel (the layered layout's idea without the texture array).
// It exists to prove that a layout is one C++ file, one GLSL file and a registration: the
// EveryLayout tests run on it like on the built-in ones, and its parameter (testSlots, the slots
// per pixel) becomes a FragmentCollector property with nothing else edited.
#include "test_layout_plugin.h"

#include "core/error.h"
#include "gl/shader_source.h"
#include "glsl/util/bindings.h"
#include "render/abuffer.h"

namespace strata::test {
namespace {

constexpr int kSlots = 160;  // the default: the EveryLayout tests put up to 150 in a pixel

class SlotsStorage : public ABuffer {
public:
    std::string_view layout() const override { return "testSlots"; }
    std::vector<gl::ShaderDefine> defines() const override {
        return {{"STRATA_LAYOUT_FILE", "\"test/slots_layout.glsl\""},
                {"TEST_SLOTS", std::to_string(slotsPerPixel)}};
    }
    void bind() const override {
        counters.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_COUNTERS);
        counts.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_COUNTS);
        slots.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_FRAGMENTS);
    }
    std::size_t bytesAllocated() const override {
        return counters.size() + counts.size() + slots.size();
    }
    std::size_t bytesUsed() const override { return counts.size() + std::size_t(fragments) * 8; }

    int slotsPerPixel = kSlots;
    gl::Buffer counts;
    gl::Buffer slots;
};

class SlotsLayout : public ABufferLayout {
public:
    explicit SlotsLayout(const ABufferSettings& settings) : slots_(settings.get("testSlots")) {}
    std::string_view name() const override { return "testSlots"; }
    std::vector<gl::ShaderDefine> defines() const override {
        SlotsStorage s;
        s.slotsPerPixel = slots_;
        return s.defines();
    }
    void release() override { kept_.reset(); }

    std::shared_ptr<const ABuffer> capture(const CaptureFrame& frame) override {
        const std::size_t pixels = std::size_t(frame.size.x) * frame.size.y;
        const auto* upstream = dynamic_cast<const SlotsStorage*>(frame.upstream);
        const auto storage = reusable(kept_, frame);
        storage->slotsPerPixel = slots_;
        const std::size_t perPixel = std::size_t(slots_);
        storage->capacity = static_cast<std::uint32_t>(pixels * perPixel);
        frame.allocations->ensureWords(storage->counters, STRATA_COUNTER_WORDS, 0);
        frame.allocations->ensureWords(storage->counts, pixels, 0);
        frame.allocations->ensureBytes(storage->slots, pixels * perPixel * 8);
        if (upstream) {
            copyBuffer(upstream->counts, storage->counts, pixels * 4);
            copyBuffer(upstream->slots, storage->slots, pixels * perPixel * 8);
        }
        frame.timers->begin("capture");
        frame.draw(*storage, false);
        frame.timers->end();
        if (readCounters(storage->counters)[STRATA_COUNTER_DROPPED] > 0)
            throw Error("testSlots: more than " + std::to_string(slots_) + " fragments in a pixel");
        std::uint64_t stored = 0;
        for (std::uint32_t c : storage->counts.download<std::uint32_t>())
            stored += c;
        storage->fragments = stored;
        return storage;
    }

private:
    int slots_;
    std::shared_ptr<SlotsStorage> kept_;
};

}  // namespace

void registerSlotsLayout() {
    static const bool registered = [] {
        gl::ShaderSearchPath::addDirectory(STRATA_TEST_GLSL_DIR);
        ABufferLayouts::add(
            {"testSlots",
             "a test's fixed slots per pixel",
             [](const ABufferSettings& s) { return std::make_unique<SlotsLayout>(s); },
             {{"testSlots", "Test slots", kSlots, 1, 1024,
               "Slots per pixel of the testSlots layout"}}});
        return true;
    }();
    (void)registered;
}

}  // namespace strata::test
