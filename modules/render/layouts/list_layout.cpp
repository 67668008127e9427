#include "render/layouts/list_layout.h"

#include <algorithm>
#include <limits>

#include "core/error.h"
#include "glsl/util/bindings.h"

namespace strata {

void ListStorage::bind() const {
    counters.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_COUNTERS);
    heads.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_HEADS);
    storage.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_FRAGMENTS);
    if (pages.size())
        pages.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_ABUFFER_PAGES);
}

std::size_t ListStorage::bytesAllocated() const {
    return counters.size() + heads.size() + storage.size() + pages.size();
}

std::shared_ptr<const ABuffer> ListLayout::capture(const CaptureFrame& frame) {
    const std::size_t pixels = static_cast<std::size_t>(frame.size.x) * frame.size.y;
    const auto storage = storageFor(frame);
    GpuAllocations& alloc = *frame.allocations;
    const auto* upstream = dynamic_cast<const ListStorage*>(frame.upstream);
    if (frame.upstream && !upstream)
        throw Error("FragmentCollector: the upstream A-buffer is not a " + std::string(name()));
    const std::uint32_t upstreamUnits = upstream ? upstream->allocated : 0;
    // The unit buffer is the largest: its size decides what fits in one storage block.
    const auto maxUnits = static_cast<std::uint32_t>(std::min<std::size_t>(
        maxStorageBlockBytes() / unitBytes(), std::numeric_limits<std::uint32_t>::max()));
    std::uint32_t capacity =
        capacity_.units(frame.fragmentsPerPixel / fragmentsPerUnit() * double(pixels),
                        frame.expectedFragments, maxUnits);

    frame.timers->begin("capture");
    int retries = 0;
    std::uint32_t needed = 0;
    for (int attempt = 0;; ++attempt) {
        storage->capacity = std::max(capacity, upstreamUnits + 64);
        checkStorageBlock(name(), std::size_t(storage->capacity) * unitBytes());
        alloc.ensureWords(storage->counters, STRATA_COUNTER_WORDS, 0);
        alloc.ensureWords(storage->heads, pixels, STRATA_ABUFFER_END);
        alloc.ensureBytes(storage->storage, std::size_t(storage->capacity) * unitBytes());
        if (unitWords() > 0)
            alloc.ensureWords(storage->pages, std::size_t(storage->capacity) * unitWords(), 0);
        if (upstream) {
            copyBuffer(upstream->heads, storage->heads, pixels * 4);
            copyBuffer(upstream->storage, storage->storage,
                       std::size_t(upstreamUnits) * unitBytes());
            if (unitWords() > 0)
                copyBuffer(upstream->pages, storage->pages,
                           std::size_t(upstreamUnits) * unitWords() * 4);
            const std::uint32_t words[STRATA_COUNTER_WORDS] = {upstreamUnits};
            storage->counters.upload(words, sizeof(words));
        }
        frame.draw(*storage, false);
        const auto counters = readCounters(storage->counters);
        needed = counters[STRATA_COUNTER_FRAGMENTS];
        const std::uint32_t dropped = counters[STRATA_COUNTER_DROPPED];
        if (dropped == 0)
            break;
        if (attempt == kMaxRetries || storage->capacity >= maxUnits) {
            throw ABufferFull("FragmentCollector: " + std::to_string(dropped) +
                              " fragments found no room in " + std::to_string(storage->capacity) +
                              " " + unitName() + " after " + std::to_string(attempt) +
                              " larger retries (the GPU's largest storage block holds " +
                              std::to_string(maxUnits) +
                              "); use a smaller image or the counted layout");
        }
        capacity =
            capacity_.retry(neededUnits(storage->capacity, needed, dropped, pixels), maxUnits);
        ++retries;
    }
    frame.timers->end();
    storage->allocated = needed;
    storage->fragments = storedFragments(*storage);
    capacity_.settle(needed, maxUnits, *frame.stats);
    (*frame.stats)["retries"] = frame.stats->value("retries", 0) + retries;
    return storage;
}

}  // namespace strata
