// The paged list: a head per pixel, linked pages of pageSize fragments handed out by one
// atomic counter, lock-free (the paper's page-based list). GLSL:
// glsl/abuffer/layouts/paged_list.glsl.
#include <cmath>

#include "core/error.h"
#include "render/layouts/list_layout.h"

namespace strata {
namespace {

class PagedListStorage : public ListStorage {
public:
    std::string_view layout() const override { return "pagedList"; }
    std::vector<gl::ShaderDefine> defines() const override {
        return {{"STRATA_LAYOUT_FILE", "\"abuffer/layouts/paged_list.glsl\""},
                {"STRATA_PAGE_SIZE", std::to_string(pageSize)}};
    }
    std::size_t bytesUsed() const override {
        return heads.size() + std::size_t(allocated) * (std::size_t(pageSize) * 8 + 8);
    }
    int pageSize = 8;
};

class PagedListLayout : public ListLayout {
public:
    explicit PagedListLayout(const ABufferSettings& settings)
        : pageSize_(settings.get("pageSize")) {
        const int p = pageSize_;
        if (p != 1 && p != 2 && p != 4 && p != 8 && p != 16) {
            throw Error("FragmentCollector: pageSize " + std::to_string(p) +
                        " is not one of 1, 2, 4, 8, 16");
        }
    }
    std::string_view name() const override { return "pagedList"; }
    std::vector<gl::ShaderDefine> defines() const override {
        PagedListStorage s;
        s.pageSize = pageSize_;
        return s.defines();
    }
    void release() override { kept_.reset(); }

protected:
    std::shared_ptr<ListStorage> storageFor(const CaptureFrame& frame) override {
        auto storage = reusable(kept_, frame);
        storage->pageSize = pageSize_;
        return storage;
    }
    std::size_t unitBytes() const override { return std::size_t(pageSize_) * 8; }
    std::size_t unitWords() const override { return 2; }
    double fragmentsPerUnit() const override { return pageSize_; }
    const char* unitName() const override { return "pages"; }
    // Every dropped fragment bumped the page counter once, so count pages for the dropped
    // fragments instead, plus one partial last page per pixel at worst.
    double neededUnits(std::uint32_t capacity, std::uint32_t, std::uint32_t dropped,
                       std::size_t pixels) const override {
        return double(capacity) + std::ceil(double(dropped) / pageSize_) +
               std::min<double>(double(pixels), double(dropped));
    }
    // What the pages hold (a page's fill may run past the page size).
    std::uint64_t storedFragments(const ListStorage& storage) const override {
        const auto pageWords = storage.pages.download<std::uint32_t>();
        std::uint64_t stored = 0;
        for (std::uint32_t page = 0; page < storage.allocated; ++page) {
            stored += std::min<std::uint32_t>(pageWords[2 * page], std::uint32_t(pageSize_));
        }
        return stored;
    }

private:
    int pageSize_;
    std::shared_ptr<PagedListStorage> kept_;
};

}  // namespace

ABufferLayoutInfo pagedListLayout() {
    return {"pagedList",
            "linked pages of pageSize fragments",
            [](const ABufferSettings& s) { return std::make_unique<PagedListLayout>(s); },
            {{"pageSize", "Page size", 8, 1, 16,
              "Fragments per page of the paged list: 1, 2, 4, 8 or 16"}}};
}

}  // namespace strata
