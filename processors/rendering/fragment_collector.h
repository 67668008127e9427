#pragma once

#include <array>
#include <memory>
#include <vector>

#include "core/processor.h"
#include "data/data_properties.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "gl/timer_query.h"
#include "ports/fragment_list_port.h"
#include "ports/mesh_port.h"

namespace strata {

// The A-buffer capture pass. Owns the camera and the image size: the fragment list it outputs
// records both, so that everything downstream renders with exactly this camera.
//
// Opaque meshes (opacity 1) are drawn first into a depth pre-pass (Blinn-Phong headlight
// shading); transparent ones are then shaded and stored as fragments (colour, opacity, ray
// depth) in one of four layouts, and fragments behind opaque surfaces are never stored. With
// opaqueMeshes = fragments, opaque meshes are stored like transparent ones instead. Global
// buffers grow (and re-render) when a frame needs more than they hold, grow ahead (without
// re-rendering) after a frame that filled most of them, and shrink again after a while of
// using much less; storage is kept from frame to frame while it fits; a layered A-buffer whose
// per-pixel depth overflows re-captures the frame into a linked list under the `nearest` policy.
// Nothing overflows silently: every retry, fallback and dropped fragment is in the statistics.
//
// Early fragment discarding (property earlyDiscard, the paper's heuristic): while cameraMoving
// is on, fragments farther than the previous frame's opaque-enough depth times (1 + margin) are
// not stored. When the camera stops (cameraMoving off) the next frame is complete again.
class FragmentCollector : public Processor {
public:
    explicit FragmentCollector(std::string identifier);
    ~FragmentCollector() override;

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void initializeResources() override;
    void process() override;
    Json statistics() const override { return statistics_; }

    CameraProperty& camera() { return camera_; }
    IntVec2Property& size() { return size_; }

    // Growth: at most this many re-renders per frame (the first retry already allocates what
    // the failed pass counted, plus headroom).
    static constexpr int kMaxRetries = 3;

private:
    struct GpuMesh;
    struct Pass;
    const GpuMesh& upload(const std::shared_ptr<const Mesh>& mesh);
    std::shared_ptr<gl::Texture2D> reusableTarget(std::shared_ptr<gl::Texture2D>& kept,
                                                  glm::ivec2 size, GLenum format);
    std::shared_ptr<ABufferStorage> reusableStorage(ABufferLayout layout, glm::ivec2 size);
    void ensureBytes(gl::Buffer& buffer, std::size_t bytes);
    void ensureWords(gl::Buffer& buffer, std::size_t words, std::uint32_t value);
    const gl::Program& captureProgram(ABufferLayout layout, bool countPass, bool earlyDiscard);
    void drawMeshes(const gl::Program& program,
                    const std::vector<std::shared_ptr<const Mesh>>& meshes, const Camera& camera,
                    glm::ivec2 size);
    std::shared_ptr<ABufferStorage> capture(ABufferLayout layout,
                                            const std::vector<std::shared_ptr<const Mesh>>& meshes,
                                            const FragmentList& list,
                                            const ABufferStorage* upstream, Json& stats);

    IntVec2Property size_;
    CameraProperty camera_;
    OptionProperty layout_;
    IntProperty pageSize_;
    IntProperty maxDepth_;
    OptionProperty overflow_;
    ColorAlphaProperty markColor_;
    FloatProperty fragmentsPerPixel_;
    BoolProperty earlyDiscard_;
    FloatProperty discardMargin_;
    BoolProperty cameraMoving_;
    OptionProperty opaqueMeshes_;
    MeshMultiInport meshes_;
    FragmentListInport append_;
    FragmentListOutport fragments_;

    gl::Program opaqueProgram_;
    gl::ProgramCache capturePrograms_;
    gl::Program prefixSumProgram_;
    gl::Program relocateProgram_;
    std::vector<std::unique_ptr<GpuMesh>> gpuMeshes_;
    gl::GpuTimers timers_;

    // Global-buffer capacity kept from frame to frame (nodes or pages), with the count of
    // consecutive frames that used less than a quarter of it (shrink hysteresis).
    std::uint32_t capacity_ = 0;
    int lowUseFrames_ = 0;
    std::shared_ptr<EarlyDiscardState> discardState_;
    // The opaque pass's targets, handed on in the FragmentList and reused by the next frame when
    // nothing but this collector and its last output holds them (see reusableTarget).
    std::shared_ptr<gl::Texture2D> opaqueColor_, opaqueDepth_, depthBuffer_;
    // Last frame's A-buffer storage per layout (the layered fallback keeps a linked list too),
    // reused while it fits (see reusableStorage), and the GPU bytes this frame allocated.
    std::array<std::shared_ptr<ABufferStorage>, 4> keptStorage_;
    std::size_t bytesAllocatedThisFrame_ = 0;
    bool programsReady_ = false;
    bool discarding_ = false;  // this frame discards (earlyDiscard on, camera moving, depths known)
    gl::Buffer discardCounts_;
    Json statistics_ = Json::object();
};

}  // namespace strata
