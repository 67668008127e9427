#include "render/abuffer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "core/error.h"
#include "core/limits.h"
#include "gl/capabilities.h"

namespace strata {

// The built-in layouts, one file each in modules/render/layouts/.
ABufferLayoutInfo linkedListLayout();
ABufferLayoutInfo pagedListLayout();
ABufferLayoutInfo layeredLayout();
ABufferLayoutInfo countedLayout();

namespace {

struct Registry {
    std::mutex mutex;
    std::vector<ABufferLayoutInfo> layouts;
};

Registry& registry() {
    static Registry* instance = [] {
        auto* r = new Registry;
        // Registration: adding a layout is one line here (or ABufferLayouts::add from a module).
        r->layouts = {linkedListLayout(), pagedListLayout(), layeredLayout(), countedLayout()};
        return r;
    }();
    return *instance;
}

}  // namespace

void ABufferLayouts::add(ABufferLayoutInfo info) {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    if (info.name.empty() || !info.create)
        throw Error("A-buffer layout: a layout needs a name and a factory");
    for (const auto& layout : r.layouts) {
        if (layout.name == info.name)
            throw Error("A-buffer layout '" + info.name + "' is registered already");
    }
    for (const ABufferParameter& p : info.parameters) {
        const std::string who = "A-buffer layout '" + info.name + "': parameter '" + p.name + "'";
        if (p.name.empty() || p.minValue > p.maxValue || p.defaultValue < p.minValue ||
            p.defaultValue > p.maxValue) {
            throw Error(who + " needs a name and a default inside [min, max]");
        }
        for (const auto& layout : r.layouts) {
            for (const ABufferParameter& q : layout.parameters) {
                if (q.name == p.name)
                    throw Error(who + " is declared by layout '" + layout.name + "' already");
            }
        }
    }
    r.layouts.push_back(std::move(info));
}

std::vector<ABufferParameter> ABufferLayouts::parameters() {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    std::vector<ABufferParameter> out;
    for (const auto& layout : r.layouts)
        out.insert(out.end(), layout.parameters.begin(), layout.parameters.end());
    return out;
}

int ABufferSettings::get(const std::string& name) const {
    if (const auto it = values.find(name); it != values.end())
        return it->second;
    for (const ABufferParameter& p : ABufferLayouts::parameters()) {
        if (p.name == name)
            return p.defaultValue;
    }
    throw std::logic_error("A-buffer settings: no layout declares the parameter '" + name + "'");
}

std::vector<std::string> ABufferLayouts::names() {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    std::vector<std::string> out;
    for (const auto& layout : r.layouts)
        out.push_back(layout.name);
    return out;
}

std::string ABufferLayouts::help() {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    std::string out;
    for (const auto& layout : r.layouts)
        out += (out.empty() ? "" : "; ") + layout.name + ": " + layout.help;
    return out;
}

std::unique_ptr<ABufferLayout> ABufferLayouts::create(const std::string& name,
                                                      const ABufferSettings& settings) {
    std::function<std::unique_ptr<ABufferLayout>(const ABufferSettings&)> factory;
    std::string known;
    {
        Registry& r = registry();
        std::lock_guard lock(r.mutex);
        for (const auto& layout : r.layouts) {
            known += (known.empty() ? "" : ", ") + layout.name;
            if (layout.name == name)
                factory = layout.create;
        }
    }
    if (!factory)
        throw Error("unknown A-buffer layout '" + name + "' (layouts: " + known + ")");
    return factory(settings);
}

std::vector<gl::ShaderDefine> noFragmentsDefines() {
    return {{"STRATA_LAYOUT_FILE", "\"abuffer/layouts/no_fragments.glsl\""}};
}

void GpuAllocations::ensureBytes(gl::Buffer& buffer, std::size_t bytes) {
    if (buffer.size() != bytes) {
        buffer.allocate(bytes);
        bytes_ += bytes;
    }
}

void GpuAllocations::ensureWords(gl::Buffer& buffer, std::size_t words, std::uint32_t value) {
    ensureBytes(buffer, std::max<std::size_t>(words, 1) * 4);
    buffer.clear(value);
}

std::size_t maxStorageBlockBytes() {
    const double largest = double(gl::queryCapabilities().maxShaderStorageBlockSize);
    return static_cast<std::size_t>(
        lowerByEnvironment(largest, "STRATA_STORAGE_BLOCK", "A-buffer"));
}

void checkStorageBlock(std::string_view layout, std::size_t bytes) {
    const std::size_t largest = maxStorageBlockBytes();
    if (bytes > largest) {
        throw ABufferFull(
            "FragmentCollector: the " + std::string(layout) + " A-buffer needs " +
            std::to_string(bytes) + " bytes, more than the GPU's largest storage block (" +
            std::to_string(largest) + " bytes); use a smaller image, maxDepth or another layout");
    }
}

std::array<std::uint32_t, STRATA_COUNTER_WORDS> readCounters(const gl::Buffer& counters) {
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::array<std::uint32_t, STRATA_COUNTER_WORDS> words{};
    counters.download(words.data(), sizeof(words));
    return words;
}

void copyBuffer(const gl::Buffer& from, gl::Buffer& to, std::size_t bytes) {
    if (bytes > 0)
        glCopyNamedBufferSubData(from.id(), to.id(), 0, 0, static_cast<GLsizeiptr>(bytes));
}

std::uint32_t GrowingCapacity::units(double firstGuess, std::uint64_t expected,
                                     std::uint32_t maxUnits) {
    if (capacity_ == 0)
        capacity_ =
            static_cast<std::uint32_t>(std::min<double>(std::ceil(firstGuess) + 64, maxUnits));
    if (expected > 0) {
        capacity_ = static_cast<std::uint32_t>(
            std::min<double>(std::max<double>(capacity_, double(expected) + 64), maxUnits));
    }
    return capacity_;
}

std::uint32_t GrowingCapacity::retry(double neededUnits, std::uint32_t maxUnits) {
    // Headroom, but never past what one storage block holds: the true need may still fit.
    capacity_ = static_cast<std::uint32_t>(
        std::min<double>(std::ceil(neededUnits * 1.5) + 64, double(maxUnits)));
    return capacity_;
}

// Grow ahead: a frame that filled more than four fifths makes the next one start with half as
// much again, so that a scene growing from frame to frame (a zoom, an orbit bringing more
// layers into view) is not rendered twice for it (issue 11). Shrink with hysteresis: only
// after several frames that used under a quarter.
void GrowingCapacity::settle(std::uint32_t used, std::uint32_t maxUnits, Json& stats) {
    if (std::uint64_t(used) * 5 > std::uint64_t(capacity_) * 4 && capacity_ < maxUnits) {
        capacity_ = static_cast<std::uint32_t>(
            std::min<double>(std::ceil(double(used) * 1.5) + 64, double(maxUnits)));
        lowUseFrames_ = 0;
        stats["grown"] = true;
    } else if (std::uint64_t(used) * 4 < capacity_) {
        if (++lowUseFrames_ >= 8) {
            capacity_ = std::max<std::uint32_t>(used * 2, 64);
            lowUseFrames_ = 0;
            stats["shrunk"] = true;
        }
    } else {
        lowUseFrames_ = 0;
    }
}

}  // namespace strata
