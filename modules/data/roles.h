#pragma once
// Roles: small interfaces a processor implements so that the front doors (`strata run`, the
// viewer, the editor, Python, `--distribute data`) find what they act on by what it does, not
// by its type name. The shipped processors implement them (FragmentCollector: ViewRole;
// ImageWriter and DeepImageWriter: FrameWriterRole; HybridCompositor: BrickCompositorRole), and
// a plugin's processors can too: the front doors then treat them as they treat the shipped
// ones (tests/modules: a plugin's view and writer get --size, --orbit, --frames and --sweep).
//
// A role hands out properties, not setters, so that a front door changes a value the way a
// workspace or the editor does (checked, named, undoable, invalidating what depends on it).

#include <optional>
#include <string>
#include <vector>

#include "core/network.h"
#include "core/port.h"
#include "data/camera.h"
#include "data/data_properties.h"
#include "data/image.h"

namespace strata {

// Owns a view: the image size, the camera and whether the camera frames the inputs (fit), and
// whether the camera is moving (interaction: a processor may render cheaper frames then). The
// command line's --size, --fit, --orbit, --path and --interactive, the viewer, the editor's
// camera and Python's orbit and live view act on it.
class ViewRole {
public:
    virtual ~ViewRole() = default;
    virtual Processor& processor() = 0;
    virtual IntVec2Property& sizeProperty() = 0;
    virtual CameraProperty& cameraProperty() = 0;
    virtual BoolProperty& fitProperty() = 0;
    virtual BoolProperty& movingProperty() = 0;
    // The world box only whose contents are rendered ([] off): a data-parallel run gives each
    // rank its brick through it. Null when the view cannot be clipped.
    virtual FloatListProperty* clipBoxProperty() { return nullptr; }
    // The camera the last run rendered with (the fitted one when fit is on); none before a run.
    virtual std::optional<Camera> renderedCamera() const = 0;
};

// Writes one file per run, numbered for the frames of an animation (frame, -1 for none) and
// suffixed for the values of a sweep: `strata run --orbit/--path/--sweep` and Python's
// animations set both.
class FrameWriterRole {
public:
    virtual ~FrameWriterRole() = default;
    virtual Processor& processor() = 0;
    virtual IntProperty& frameProperty() = 0;
    virtual StringProperty& suffixProperty() = 0;
};

// Renders an image that `strata run --distribute data` composites across ranks: every rank
// renders the brick its view's clip box holds over a transparent background, hands out its
// sub-sample image (before a supersampled render's downsample), and rank 0 composites them in
// visibility order. The viewer shows its image (and its depth complexity, where it has one).
class BrickCompositorRole {
public:
    virtual ~BrickCompositorRole() = default;
    virtual Processor& processor() = 0;
    virtual ColorAlphaProperty& backgroundProperty() = 0;
    // On: the image output holds the resolve at the capture's grid (every sub-sample).
    virtual void setSubsampleOutput(bool on) = 0;
    // The rendered image (colour and depth), and the depth complexity (null where none).
    virtual Outport<Image>& imageOutport() = 0;
    virtual Outport<Image>* complexityOutport() { return nullptr; }
    // Outputs whose bricks cannot be composited, with what they hold ("deep images"): a
    // data-parallel run refuses to start while one is read.
    struct Uncompositable {
        const OutportBase* port;
        std::string what;
    };
    virtual std::vector<Uncompositable> uncompositableOutports() const { return {}; }
    // Where its fragments come from (the view whose camera and clip box it renders with).
    virtual InportBase& fragmentsInport() = 0;
};

// The processors of `network` that have the role, in the network's order.
template <class Role>
std::vector<Role*> processorsWithRole(const Network& network) {
    std::vector<Role*> out;
    for (const auto& p : network.processors()) {
        if (auto* role = dynamic_cast<Role*>(p.get()))
            out.push_back(role);
    }
    return out;
}

template <class Role>
Role* roleOf(Processor& processor) {
    return dynamic_cast<Role*>(&processor);
}

template <class Role>
const Role* roleOf(const Processor& processor) {
    return dynamic_cast<const Role*>(&processor);
}

// The names of the roles a processor has ("view", "frameWriter", "brickCompositor"), for the
// editor's page and Python.
std::vector<std::string> roleNames(const Processor& processor);

}  // namespace strata
