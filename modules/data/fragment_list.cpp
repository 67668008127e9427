#include "fragment_list.h"

#include "core/error.h"
#include "glsl/util/bindings.h"

namespace strata {

std::string_view layoutName(ABufferLayout layout) {
    switch (layout) {
        case ABufferLayout::LinkedList: return "linkedList";
        case ABufferLayout::PagedList: return "pagedList";
        case ABufferLayout::Layered: return "layered";
        case ABufferLayout::Counted: return "counted";
    }
    return "?";
}

ABufferLayout layoutFromName(const std::string& name) {
    for (auto layout : {ABufferLayout::LinkedList, ABufferLayout::PagedList, ABufferLayout::Layered,
                        ABufferLayout::Counted}) {
        if (layoutName(layout) == name) return layout;
    }
    throw Error("unknown A-buffer layout '" + name +
                "' (layouts: linkedList, pagedList, layered, counted)");
}

std::size_t ABufferStorage::bytesAllocated() const {
    const std::size_t layerBytes =
        layers ? std::size_t(layers->width()) * layers->height() * layers->depth() * 8 : 0;
    return counters.size() + heads.size() + counts.size() + offsets.size() + storage.size() +
           pages.size() + layerBytes;
}

std::size_t ABufferStorage::bytesUsed() const {
    const std::size_t perPixel = heads.size() + counts.size() + offsets.size();
    switch (layout) {
        case ABufferLayout::LinkedList: return perPixel + std::size_t(allocated) * 12;
        case ABufferLayout::PagedList:
            return perPixel + std::size_t(allocated) * (std::size_t(pageSize) * 8 + 8);
        case ABufferLayout::Layered: return perPixel + std::size_t(fragments) * 8;
        case ABufferLayout::Counted: return perPixel + std::size_t(fragments) * 8;
    }
    return 0;
}

void ABufferStorage::bind() const {
    if (counters.size()) counters.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_COUNTERS);
    if (heads.size()) heads.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_HEADS);
    if (counts.size()) counts.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_COUNTS);
    if (offsets.size()) offsets.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_OFFSETS);
    if (storage.size()) storage.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_FRAGMENTS);
    if (pages.size()) pages.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_PAGES);
    if (layers) layers->bindImage(STRATA_IMAGE_ABUFFER_LAYERS, GL_READ_WRITE);
}

}  // namespace strata
