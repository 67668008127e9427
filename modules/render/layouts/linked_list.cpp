// The linked list (the paper's single-fragment list): a head per pixel, a global buffer of
// 12-byte nodes (fragment and next node) handed out by one atomic counter. GLSL:
// glsl/abuffer/layouts/linked_list.glsl.
#include "render/layouts/list_layout.h"

namespace strata {
namespace {

class LinkedListStorage : public ListStorage {
public:
    std::string_view layout() const override { return "linkedList"; }
    std::vector<gl::ShaderDefine> defines() const override {
        return {{"STRATA_LAYOUT_FILE", "\"abuffer/layouts/linked_list.glsl\""}};
    }
    std::size_t bytesUsed() const override { return heads.size() + std::size_t(allocated) * 12; }
};

class LinkedListLayout : public ListLayout {
public:
    std::string_view name() const override { return "linkedList"; }
    std::vector<gl::ShaderDefine> defines() const override { return LinkedListStorage().defines(); }
    void release() override { kept_.reset(); }

protected:
    std::shared_ptr<ListStorage> storageFor(const CaptureFrame& frame) override {
        return reusable(kept_, frame);
    }
    std::size_t unitBytes() const override { return 12; }
    std::size_t unitWords() const override { return 0; }
    double fragmentsPerUnit() const override { return 1.0; }
    const char* unitName() const override { return "nodes"; }
    // The node counter kept counting past the end: it is the exact fragment count.
    double neededUnits(std::uint32_t, std::uint32_t counted, std::uint32_t,
                       std::size_t) const override {
        return double(counted);
    }
    std::uint64_t storedFragments(const ListStorage& storage) const override {
        return storage.allocated;
    }

private:
    std::shared_ptr<LinkedListStorage> kept_;
};

}  // namespace

ABufferLayoutInfo linkedListLayout() {
    return {"linkedList", "single fragments in a global list",
            [](const ABufferSettings&) { return std::make_unique<LinkedListLayout>(); }};
}

}  // namespace strata
