#include "fragment_collector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/strings.h"
#include "data/camera_frame.h"
#include "gl/capabilities.h"
#include "gl/context.h"
#include "glsl/util/bindings.h"

namespace strata {

// Interleaved vertex as the mesh shaders read it.
struct Vertex {
    glm::vec3 position;
    glm::vec3 normal;
    glm::vec4 color;
};

struct FragmentCollector::GpuMesh {
    std::weak_ptr<const Mesh> source;
    gl::Buffer vertices;
    gl::Buffer indices;
    gl::VertexArray layout;
    GLsizei indexCount = 0;
};

const ProcessorInfo& FragmentCollector::processorInfo() {
    static const ProcessorInfo info{
        "FragmentCollector", "Fragment Collector", "Rendering",
        "The A-buffer capture pass: opaque meshes go to a depth pre-pass, transparent ones are "
        "stored as fragments (linked list, paged list, layered or counted layout); owns the "
        "camera and image size."};
    return info;
}

FragmentCollector::FragmentCollector(std::string identifier)
    : Processor(std::move(identifier)),
      size_("size", "Image size", {512, 512}, {1, 1}, {16384, 16384}, "Width and height in pixels"),
      camera_("camera", "Camera", Camera{}, "The camera the scene is captured (and ray cast) with"),
      layout_("layout", "Layout", {"linkedList", "pagedList", "layered", "counted"}, "pagedList",
              "linkedList: single fragments; pagedList: linked pages of pageSize fragments; "
              "layered: maxDepth layers per pixel; counted: count pass + prefix sum, exact memory",
              InvalidationLevel::Resources),
      pageSize_("pageSize", "Page size", 8, 1, 16,
                "Fragments per page of the paged list: 1, 2, 4, 8 or 16",
                InvalidationLevel::Resources),
      maxDepth_("maxDepth", "Max depth", 64, 1, 1024,
                "Fragments per pixel the layered layout holds", InvalidationLevel::Resources),
      overflow_("overflow", "Overflow", {"nearest", "mark"}, "nearest",
                "When a pixel has more fragments than a per-pixel limit: nearest keeps the "
                "nearest and blends the rest approximately (right coverage); mark paints the "
                "pixel with the mark colour"),
      markColor_("markColor", "Mark colour", {1.0, 0.0, 1.0, 1.0},
                 "Colour of overflowing pixels under the mark policy"),
      fragmentsPerPixel_("fragmentsPerPixel", "Initial fragments per pixel", 4.0, 0.0, 1024.0,
                         "First size of the global fragment buffer, as fragments per pixel; it "
                         "grows (re-rendering the frame) when a frame needs more"),
      earlyDiscard_("earlyDiscard", "Early fragment discarding", false,
                    "While the camera moves, skip fragments behind the depth at which the previous "
                    "frame became opaque enough (plus the margin)",
                    InvalidationLevel::Resources),
      discardMargin_("discardMargin", "Discard margin", 0.05, 0.0, 10.0,
                     "Fraction of the ray depth kept behind the previous frame's opaque depth "
                     "(0.05: 5 %, as in the paper)"),
      cameraMoving_("cameraMoving", "Camera moving", false,
                    "Set while the camera moves (by the viewer, or strata run --interactive); "
                    "early discarding only applies then"),
      opaqueMeshes_("opaqueMeshes", "Opaque meshes", {"prePass", "fragments"}, "prePass",
                    "prePass: opaque meshes are drawn with a depth test first, so nothing behind "
                    "them is ever stored; fragments: they are stored in the A-buffer like "
                    "transparent ones (the paper's setup; more memory and sorting, same image)"),
      meshes_("meshes", "Meshes to render, opaque or transparent"),
      append_("append", "A fragment list to add these meshes to (same camera, size and layout)",
              true),
      fragments_("fragments", "The captured fragments with their camera and image size") {
    addProperty(size_);
    addProperty(camera_);
    addProperty(layout_);
    addProperty(pageSize_);
    addProperty(maxDepth_);
    addProperty(overflow_);
    addProperty(markColor_);
    addProperty(fragmentsPerPixel_);
    addProperty(earlyDiscard_);
    addProperty(discardMargin_);
    addProperty(cameraMoving_);
    addProperty(opaqueMeshes_);
    addPort(meshes_);
    addPort(append_);
    addPort(fragments_);
}

FragmentCollector::~FragmentCollector() = default;

void FragmentCollector::initializeResources() {
    gl::Context::shared();
    const int pageSize = pageSize_.get();
    if (pageSize != 1 && pageSize != 2 && pageSize != 4 && pageSize != 8 && pageSize != 16) {
        throw Error("FragmentCollector: pageSize " + std::to_string(pageSize) +
                    " is not one of 1, 2, 4, 8, 16");
    }
    // Compiled once for the life of the processor: a layout, page size or maxDepth change
    // picks another capture variant from the cache, and switching back compiles nothing.
    if (!programsReady_) {
        opaqueProgram_ = gl::Program::graphics("mesh/mesh.vert", "mesh/opaque.frag");
        prefixSumProgram_ = gl::Program::compute("abuffer/prefix_sum.comp");
        relocateProgram_ = gl::Program::compute("abuffer/relocate.comp");
        capturePrograms_ = gl::ProgramCache::graphics("mesh/mesh.vert", "abuffer/capture.frag");
        programsReady_ = true;
    }
    capacity_ = 0;
    lowUseFrames_ = 0;
    keptStorage_ = {};
}

const gl::Program& FragmentCollector::captureProgram(ABufferLayout layout, bool countPass,
                                                     bool earlyDiscard) {
    std::vector<gl::ShaderDefine> defines = {
        {"STRATA_LAYOUT", std::to_string(static_cast<int>(layout))},
        {"STRATA_PAGE_SIZE", std::to_string(pageSize_.get())},
        {"STRATA_MAX_DEPTH", std::to_string(maxDepth_.get())}};
    if (countPass)
        defines.push_back({"STRATA_COUNT_PASS", "1"});
    if (earlyDiscard)
        defines.push_back({"STRATA_EARLY_DISCARD", "1"});
    return capturePrograms_.get(defines);
}

const FragmentCollector::GpuMesh& FragmentCollector::upload(
    const std::shared_ptr<const Mesh>& mesh) {
    for (const auto& gpu : gpuMeshes_) {
        if (gpu->source.lock() == mesh)
            return *gpu;
    }
    mesh->validate("FragmentCollector '" + identifier() + "'");
    auto gpu = std::make_unique<GpuMesh>();
    gpu->source = mesh;
    std::vector<Vertex> vertices(mesh->positions.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) {
        vertices[i] = {mesh->positions[i], mesh->normals[i],
                       mesh->colors.empty() ? glm::vec4(mesh->color, 1.0f) : mesh->colors[i]};
    }
    if (!vertices.empty())
        gpu->vertices.allocate(vertices);
    if (!mesh->triangles.empty())
        gpu->indices.allocate(mesh->triangles);
    bytesAllocatedThisFrame_ += gpu->vertices.size() + gpu->indices.size();
    gpu->indexCount = static_cast<GLsizei>(mesh->triangles.size() * 3);
    if (gpu->indexCount > 0) {
        gpu->layout.setVertexBuffer(0, gpu->vertices, 0, sizeof(Vertex));
        gpu->layout.setAttribute(0, 0, 3, GL_FLOAT, offsetof(Vertex, position));
        gpu->layout.setAttribute(1, 0, 3, GL_FLOAT, offsetof(Vertex, normal));
        gpu->layout.setAttribute(2, 0, 4, GL_FLOAT, offsetof(Vertex, color));
        gpu->layout.setIndexBuffer(gpu->indices);
    }
    gpuMeshes_.push_back(std::move(gpu));
    return *gpuMeshes_.back();
}

void FragmentCollector::drawMeshes(const gl::Program& program,
                                   const std::vector<std::shared_ptr<const Mesh>>& meshes,
                                   const Camera& camera, glm::ivec2 size) {
    program.use();
    CameraFrame::of(camera, size).setUniforms(program);
    for (const auto& mesh : meshes) {
        const GpuMesh& gpu = upload(mesh);
        if (gpu.indexCount == 0)
            continue;
        program.set("materialColor", glm::vec4(mesh->color, mesh->opacity));
        program.set("useVertexColors", mesh->colors.empty() ? 0 : 1);
        gpu.layout.bind();
        glDrawElements(GL_TRIANGLES, gpu.indexCount, GL_UNSIGNED_INT, nullptr);
    }
}

namespace {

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

}  // namespace

// Buffers keep their size from frame to frame: (re)allocated only when the size they need
// changes, so that a camera move allocates nothing (issue 11). Every allocation is counted in
// the frame's bytesAllocatedThisFrame.
void FragmentCollector::ensureBytes(gl::Buffer& buffer, std::size_t bytes) {
    if (buffer.size() != bytes) {
        buffer.allocate(bytes);
        bytesAllocatedThisFrame_ += bytes;
    }
}

void FragmentCollector::ensureWords(gl::Buffer& buffer, std::size_t words, std::uint32_t value) {
    ensureBytes(buffer, std::max<std::size_t>(words, 1) * 4);
    buffer.clear(value);
}

// Last frame's storage of this layout when it has this frame's shape and nobody but this
// collector and its last output holds it (a downstream processor keeping last frame's list
// keeps its storage too); a new one otherwise. Its buffers keep their sizes.
std::shared_ptr<ABufferStorage> FragmentCollector::reusableStorage(ABufferLayout layout,
                                                                   glm::ivec2 size) {
    auto& kept = keptStorage_[static_cast<std::size_t>(layout)];
    const auto output = fragments_.getData();
    const long holders = 1 + (output && output->abuffer == kept ? 1 : 0);
    if (!kept || kept->size != size || kept->pageSize != pageSize_.get() ||
        kept->maxDepth != maxDepth_.get() || kept.use_count() > holders) {
        kept = std::make_shared<ABufferStorage>();
    }
    ABufferStorage& storage = *kept;
    storage.layout = layout;
    storage.pageSize = pageSize_.get();
    storage.maxDepth = maxDepth_.get();
    storage.size = size;
    storage.capacity = 0;
    storage.allocated = 0;
    storage.fragments = 0;
    storage.perPixelLimit = 0;
    return kept;
}

std::shared_ptr<ABufferStorage> FragmentCollector::capture(
    ABufferLayout layout, const std::vector<std::shared_ptr<const Mesh>>& meshes,
    const FragmentList& list, const ABufferStorage* upstream, Json& stats) {
    const glm::ivec2 size = list.size;
    const std::size_t pixels = static_cast<std::size_t>(size.x) * size.y;
    const gl::Capabilities caps = gl::queryCapabilities();
    auto checkBytes = [&](std::size_t bytes) {
        if (bytes > static_cast<std::size_t>(caps.maxShaderStorageBlockSize)) {
            throw Error("FragmentCollector: the " + std::string(layoutName(layout)) +
                        " A-buffer needs " + std::to_string(bytes) +
                        " bytes, more than the GPU's largest storage "
                        "block (" +
                        std::to_string(caps.maxShaderStorageBlockSize) +
                        " bytes); use a smaller image, maxDepth or another layout");
        }
    };

    const auto storage = reusableStorage(layout, size);

    gl::Framebuffer framebuffer;
    framebuffer.attachDepth(*list.depthBuffer);
    framebuffer.checkComplete();
    framebuffer.bind();
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_FALSE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);

    auto draw = [&](bool countPass) {
        const gl::Program& program = captureProgram(layout, countPass, discarding_);
        program.use();
        program.set("abufferSize", size);
        program.set("abufferCapacity", storage->capacity);
        storage->bind();
        if (discarding_) {
            // Cleared for every pass, so the counts are those of the last (storing) pass.
            discardCounts_.clear(0);
            discardCounts_.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_EARLY_DISCARD_COUNTS);
            discardState_->depth->bindImage(STRATA_IMAGE_EARLY_DISCARD_DEPTH, GL_READ_ONLY);
            program.set("discardScale", static_cast<float>(1.0 + discardMargin_.get()));
        }
        drawMeshes(program, meshes, list.camera, size);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT |
                        GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    };

    int retries = 0;
    if (layout == ABufferLayout::LinkedList || layout == ABufferLayout::PagedList) {
        const bool paged = layout == ABufferLayout::PagedList;
        const std::uint32_t upstreamUnits = upstream ? upstream->allocated : 0;
        if (capacity_ == 0) {
            const double perPixel = fragmentsPerPixel_.get() / (paged ? storage->pageSize : 1);
            capacity_ = static_cast<std::uint32_t>(std::ceil(perPixel * double(pixels))) + 64;
        }
        std::uint32_t needed = 0;
        // The fragment buffer is the largest: its size decides what fits in one storage block.
        const std::size_t storageUnitBytes = paged ? std::size_t(storage->pageSize) * 8 : 12;
        const auto maxUnits = static_cast<std::uint32_t>(
            std::min<std::size_t>(std::size_t(caps.maxShaderStorageBlockSize) / storageUnitBytes,
                                  std::numeric_limits<std::uint32_t>::max()));
        for (int attempt = 0;; ++attempt) {
            storage->capacity = std::max(capacity_, upstreamUnits + 64);
            checkBytes(std::size_t(storage->capacity) * storageUnitBytes);
            ensureWords(storage->counters, STRATA_COUNTER_WORDS, 0);
            ensureWords(storage->heads, pixels, STRATA_ABUFFER_END);
            ensureBytes(storage->storage, std::size_t(storage->capacity) * storageUnitBytes);
            if (paged)
                ensureWords(storage->pages, std::size_t(storage->capacity) * 2, 0);
            if (upstream) {
                // Continue the upstream lists: same heads, same nodes or pages, same counter.
                copyBuffer(upstream->heads, storage->heads, pixels * 4);
                copyBuffer(
                    upstream->storage, storage->storage,
                    std::size_t(upstreamUnits) * (paged ? std::size_t(storage->pageSize) * 8 : 12));
                if (paged)
                    copyBuffer(upstream->pages, storage->pages, std::size_t(upstreamUnits) * 8);
                const std::uint32_t words[STRATA_COUNTER_WORDS] = {upstreamUnits, 0, 0, 0};
                storage->counters.upload(words, sizeof(words));
            }
            draw(false);
            const auto counters = readCounters(storage->counters);
            needed = counters[STRATA_COUNTER_FRAGMENTS];
            if (counters[STRATA_COUNTER_DROPPED] == 0)
                break;
            if (attempt == kMaxRetries || storage->capacity >= maxUnits) {
                throw Error(
                    "FragmentCollector: " + std::to_string(counters[STRATA_COUNTER_DROPPED]) +
                    " fragments found no room in " + std::to_string(storage->capacity) +
                    (paged ? " pages" : " nodes") + " after " + std::to_string(attempt) +
                    " larger retries (the GPU's largest storage block holds " +
                    std::to_string(maxUnits) + "); use a smaller image or the counted layout");
            }
            // What this frame needs. Linked list: the node counter kept counting past the end,
            // so it is the exact fragment count. Paged list: every dropped fragment bumped the
            // page counter once, so count pages for the dropped fragments instead, plus one
            // partial last page per pixel at worst.
            const std::uint32_t dropped = counters[STRATA_COUNTER_DROPPED];
            const double estimate = paged ? double(storage->capacity) +
                                                std::ceil(double(dropped) / storage->pageSize) +
                                                std::min<double>(double(pixels), double(dropped))
                                          : double(needed);
            // Headroom, but never past what one storage block holds: the true need may still fit.
            capacity_ = static_cast<std::uint32_t>(
                std::min<double>(std::ceil(estimate * 1.5) + 64, double(maxUnits)));
            ++retries;
        }
        storage->allocated = needed;
        if (paged) {
            // Count what the pages hold (a page's fill may run past the page size).
            const auto pageWords = storage->pages.download<std::uint32_t>();
            std::uint64_t stored = 0;
            for (std::uint32_t page = 0; page < needed; ++page) {
                stored +=
                    std::min<std::uint32_t>(pageWords[2 * page], std::uint32_t(storage->pageSize));
            }
            storage->fragments = stored;
        } else {
            storage->fragments = needed;
        }
        // Grow ahead: a frame that filled more than four fifths makes the next one start with
        // half as much again, so that a scene growing from frame to frame (a zoom, an orbit
        // bringing more layers into view) is not rendered twice for it (issue 11). Shrink with
        // hysteresis: only after several frames that used under a quarter.
        if (std::uint64_t(needed) * 5 > std::uint64_t(capacity_) * 4 && capacity_ < maxUnits) {
            capacity_ = static_cast<std::uint32_t>(
                std::min<double>(std::ceil(double(needed) * 1.5) + 64, double(maxUnits)));
            lowUseFrames_ = 0;
            stats["grown"] = true;
        } else if (needed * 4 < capacity_) {
            if (++lowUseFrames_ >= 8) {
                capacity_ = std::max<std::uint32_t>(needed * 2, 64);
                lowUseFrames_ = 0;
                stats["shrunk"] = true;
            }
        } else {
            lowUseFrames_ = 0;
        }
    } else if (layout == ABufferLayout::Layered) {
        storage->capacity = static_cast<std::uint32_t>(pixels * std::size_t(storage->maxDepth));
        if (storage->maxDepth > caps.maxArrayTextureLayers) {
            throw Error("FragmentCollector: maxDepth " + std::to_string(storage->maxDepth) +
                        " is more than the GPU's " + std::to_string(caps.maxArrayTextureLayers) +
                        " texture array layers");
        }
        ensureWords(storage->counters, STRATA_COUNTER_WORDS, 0);
        ensureWords(storage->counts, pixels, 0);
        // Slots past a pixel's count are never read, so the layers need no clearing.
        if (!storage->layers) {
            storage->layers = std::make_shared<gl::Texture3D>(size.x, size.y, storage->maxDepth,
                                                              GL_RG32UI, 1, GL_TEXTURE_2D_ARRAY);
            bytesAllocatedThisFrame_ += std::size_t(storage->capacity) * 8;
        }
        if (upstream) {
            copyBuffer(upstream->counts, storage->counts, pixels * 4);
            glCopyImageSubData(upstream->layers->id(), GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0,
                               storage->layers->id(), GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0, size.x,
                               size.y, storage->maxDepth);
        }
        draw(false);
        const auto counters = readCounters(storage->counters);
        const auto counts = storage->counts.download<std::uint32_t>();
        std::uint64_t total = 0, stored = 0;
        for (std::uint32_t c : counts) {
            total += c;
            stored += std::min<std::uint32_t>(c, std::uint32_t(storage->maxDepth));
        }
        storage->fragments = stored;
        storage->allocated = static_cast<std::uint32_t>(stored);
        if (counters[STRATA_COUNTER_DROPPED] > 0) {
            stats["layeredDropped"] = counters[STRATA_COUNTER_DROPPED];
            if (overflow_.get() == "nearest") {
                // Keep the nearest maxDepth per pixel exactly: re-capture this frame into a
                // linked list sized to the counted total; the resolve keeps the nearest
                // maxDepth of each pixel and blends the rest into its tail.
                stats["fallback"] = "linkedList";
                const std::uint32_t keptCapacity = capacity_;
                capacity_ = static_cast<std::uint32_t>(total) + 64;
                auto fallback = capture(ABufferLayout::LinkedList, meshes, list, nullptr, stats);
                capacity_ = keptCapacity;
                fallback->maxDepth = storage->maxDepth;
                fallback->perPixelLimit = static_cast<std::uint32_t>(storage->maxDepth);
                return fallback;
            }
        }
    } else {
        // Counted: count, prefix sum, allocate exactly, store.
        ensureWords(storage->counters, STRATA_COUNTER_WORDS, 0);
        ensureWords(storage->counts, pixels, 0);
        ensureWords(storage->offsets, pixels, 0);
        if (upstream)
            copyBuffer(upstream->counts, storage->counts, pixels * 4);
        timers_.end();
        timers_.begin("count");
        draw(true);
        timers_.end();
        timers_.begin("prefixSum");
        storage->bind();
        prefixSumProgram_.use();
        prefixSumProgram_.set("count", static_cast<unsigned>(pixels));
        prefixSumProgram_.dispatch(glm::uvec3(1, 1, 1));
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
        const auto counters = readCounters(storage->counters);
        storage->capacity = counters[STRATA_COUNTER_FRAGMENTS];
        checkBytes(std::size_t(storage->capacity) * 8);
        // Exact counts change from frame to frame: grow with a quarter of headroom, shrink
        // only below a quarter, so that an orbit keeps one allocation.
        const std::size_t needed = std::max<std::size_t>(storage->capacity, 1) * 8;
        const std::size_t held = storage->storage.size();
        if (held < needed || held / 4 > needed) {
            // checkBytes made sure that `needed` fits in one storage block; the headroom may not.
            const auto largest = static_cast<std::size_t>(caps.maxShaderStorageBlockSize);
            ensureBytes(storage->storage, std::min(needed + needed / 4, largest));
        }
        timers_.end();
        if (upstream) {
            timers_.begin("relocate");
            // Move the upstream runs to the front of the new runs; offsets then point past them.
            storage->bind();
            upstream->counts.bindBase(GL_SHADER_STORAGE_BUFFER,
                                      STRATA_BINDING_ABUFFER_UPSTREAM_COUNTS);
            upstream->offsets.bindBase(GL_SHADER_STORAGE_BUFFER,
                                       STRATA_BINDING_ABUFFER_UPSTREAM_OFFSETS);
            upstream->storage.bindBase(GL_SHADER_STORAGE_BUFFER,
                                       STRATA_BINDING_ABUFFER_UPSTREAM_FRAGMENTS);
            relocateProgram_.use();
            relocateProgram_.set("count", static_cast<unsigned>(pixels));
            relocateProgram_.dispatchCovering(glm::uvec3(static_cast<unsigned>(pixels), 1, 1));
            glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
            timers_.end();
        }
        timers_.begin("store");
        framebuffer.bind();
        draw(false);
        storage->fragments = storage->capacity;
        storage->allocated = storage->capacity;
    }
    glDepthMask(GL_TRUE);
    stats["retries"] = stats.value("retries", 0) + retries;
    return storage;
}

// The texture kept in `kept` when it has this size and nobody but the collector and its last
// output (which this frame replaces) holds it; a new one otherwise. Creating and deleting the
// targets every frame made resident memory grow over long orbits (issue 17). A texture still
// held elsewhere (a downstream processor keeping last frame's list) is left alone.
std::shared_ptr<gl::Texture2D> FragmentCollector::reusableTarget(
    std::shared_ptr<gl::Texture2D>& kept, glm::ivec2 size, GLenum format) {
    const long holders = fragments_.getData() ? 2 : 1;
    if (!kept || kept->width() != size.x || kept->height() != size.y ||
        kept.use_count() > holders) {
        kept = std::make_shared<gl::Texture2D>(size.x, size.y, format);
        bytesAllocatedThisFrame_ += std::size_t(size.x) * size.y * (format == GL_RGBA32F ? 16 : 4);
    }
    return kept;
}

void FragmentCollector::process() {
    gl::Context::shared().makeCurrent();
    bytesAllocatedThisFrame_ = 0;
    const Camera& camera = camera_.get();
    camera.validate("FragmentCollector '" + identifier() + "'");
    const glm::ivec2 size = size_.get();
    const ABufferLayout layout = layoutFromName(layout_.get());
    const auto allMeshes = meshes_.getData();
    const auto appendTo = append_.getData();
    if (appendTo) {
        if (appendTo->size != size || !(appendTo->camera == camera)) {
            throw Error(
                "FragmentCollector: the fragment list to append to was captured with "
                "another camera or size (" +
                std::to_string(appendTo->size.x) + "x" + std::to_string(appendTo->size.y) +
                "); link the cameras and sizes");
        }
        if (appendTo->abuffer && appendTo->abuffer->layout != layout) {
            throw Error("FragmentCollector: cannot append to a '" +
                        std::string(layoutName(appendTo->abuffer->layout)) +
                        "' A-buffer with layout '" + layout_.get() + "'; use the same layout");
        }
        if (appendTo->abuffer && (appendTo->abuffer->pageSize != pageSize_.get() ||
                                  appendTo->abuffer->maxDepth != maxDepth_.get())) {
            throw Error(
                "FragmentCollector: cannot append to an A-buffer with another pageSize or "
                "maxDepth; link those properties");
        }
    }
    std::vector<std::shared_ptr<const Mesh>> opaque, transparent;
    const bool prePass = opaqueMeshes_.get() == "prePass";
    std::size_t triangles = 0;
    for (const auto& mesh : allMeshes) {
        triangles += mesh->triangles.size();
        if (mesh->isOpaque() && prePass) {
            opaque.push_back(mesh);
        } else if (mesh->opacity > 0.0f) {
            transparent.push_back(mesh);
        }
    }

    // Forget GPU copies of meshes that are no longer among the inputs.
    std::erase_if(gpuMeshes_, [&](const auto& gpu) {
        const auto source = gpu->source.lock();
        return !source || std::find(allMeshes.begin(), allMeshes.end(), source) == allMeshes.end();
    });

    auto list = std::make_shared<FragmentList>();
    list->camera = camera;
    list->size = size;
    list->overflow = overflow_.get() == "mark" ? OverflowPolicy::Mark : OverflowPolicy::Nearest;
    const glm::dvec4 mark = markColor_.get();
    list->markColor = glm::vec4(glm::dvec3(mark) * mark.a, mark.a);
    list->opaqueColor = reusableTarget(opaqueColor_, size, GL_RGBA32F);
    list->opaqueDepth = reusableTarget(opaqueDepth_, size, GL_R32F);
    list->depthBuffer = reusableTarget(depthBuffer_, size, GL_DEPTH_COMPONENT32F);

    timers_.begin("opaque");
    gl::Framebuffer framebuffer;
    framebuffer.attachColor(*list->opaqueColor, 0);
    framebuffer.attachColor(*list->opaqueDepth, 1);
    framebuffer.attachDepth(*list->depthBuffer);
    framebuffer.checkComplete();
    framebuffer.bind();
    if (appendTo) {
        for (auto [from, to] : {std::pair{appendTo->opaqueColor.get(), list->opaqueColor.get()},
                                std::pair{appendTo->opaqueDepth.get(), list->opaqueDepth.get()},
                                std::pair{appendTo->depthBuffer.get(), list->depthBuffer.get()}}) {
            glCopyImageSubData(from->id(), GL_TEXTURE_2D, 0, 0, 0, 0, to->id(), GL_TEXTURE_2D, 0, 0,
                               0, 0, size.x, size.y, 1);
        }
    } else {
        framebuffer.clearColor(0, glm::vec4(0.0f));
        framebuffer.clearColor(1, glm::vec4(std::numeric_limits<float>::infinity()));
        framebuffer.clearDepth(1.0f);
    }
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    drawMeshes(opaqueProgram_, opaque, camera, size);
    glDisable(GL_DEPTH_TEST);
    timers_.end();

    // Early discarding needs last frame's depths at this size; a new size starts over.
    if (earlyDiscard_.get()) {
        if (!discardState_ || discardState_->depth->width() != size.x ||
            discardState_->depth->height() != size.y) {
            discardState_ = std::make_shared<EarlyDiscardState>();
            discardState_->depth = std::make_shared<gl::Texture2D>(size.x, size.y, GL_R32F);
            discardCounts_.allocate(static_cast<std::size_t>(size.x) * size.y * 4);
            bytesAllocatedThisFrame_ += discardCounts_.size() + std::size_t(size.x) * size.y * 4;
        }
        list->earlyDiscard = discardState_;
    } else {
        discardState_.reset();
    }
    discarding_ = discardState_ && discardState_->valid && cameraMoving_.get();

    Json stats = Json::object();
    stats["layout"] = layout_.get();
    stats["meshes"] = allMeshes.size();
    stats["transparentMeshes"] = transparent.size();  // stored as fragments
    stats["prePassMeshes"] = opaque.size();
    stats["triangles"] = triangles;
    const ABufferStorage* upstream = appendTo ? appendTo->abuffer.get() : nullptr;
    if (!transparent.empty() || upstream) {
        timers_.begin("capture");
        list->abuffer = capture(layout, transparent, *list, upstream, stats);
        timers_.end();
        const ABufferStorage& a = *list->abuffer;
        stats["storedLayout"] = std::string(layoutName(a.layout));
        stats["fragments"] = a.fragments;
        stats["bytesAllocated"] = a.bytesAllocated();
        stats["bytesUsed"] = a.bytesUsed();
        stats["bytesPerPixel"] = double(a.bytesAllocated()) / (double(size.x) * size.y);
    } else {
        stats["fragments"] = 0;
        stats["bytesAllocated"] = 0;
        stats["retries"] = 0;
    }
    if (earlyDiscard_.get()) {
        stats["earlyDiscard"] = discarding_ ? "active" : "idle";
        if (discarding_ && list->abuffer) {
            const auto counts = discardCounts_.download<std::uint32_t>();
            std::uint64_t discarded = 0, affected = 0;
            for (std::uint32_t c : counts) {
                discarded += c;
                affected += c > 0 ? 1 : 0;
            }
            stats["discardedFragments"] = discarded;
            stats["discardPixels"] = affected;
        }
    }
    gl::Framebuffer::bindDefault();
    stats["bytesAllocatedThisFrame"] = bytesAllocatedThisFrame_;
    stats["shaderVariants"] = capturePrograms_.size();
    for (const auto& [pass, ms] : timers_.collect())
        stats["gpuMilliseconds"][pass] = ms;
    statistics_ = stats;
    list->statistics = stats;
    fragments_.setData(std::move(list));
}

}  // namespace strata
