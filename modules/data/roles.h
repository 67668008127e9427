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
#include "data/volume.h"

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
    // The scene's box that `fit` frames and the legend avoids, instead of its inputs' (nullopt:
    // the inputs'): a data-parallel rank that holds only pieces of the data is given the whole
    // scene's, agreed by all ranks.
    virtual void setSceneBounds(const std::optional<Bounds>& /*bounds*/) {}
    // What this rank's inputs of the view span, each volume as its whole grid
    // (Volume::wholeWorldBounds): the meshes and volumes it takes and the volumes the
    // processors reading it take. The ranks merge it into the scene's box (setSceneBounds).
    virtual Bounds localSceneBounds() const { return {}; }
};

// What the ranks of a data-parallel run agree on for a processor that computes its piece but
// needs a figure of the whole data (LicVolume's top speed and contrast statistics): maxima and
// sums over every rank, and this rank's brick (the half-open box whose voxels are its own, so
// that a sum counts every voxel once). Every rank makes the same calls in the same order (the
// same processors run on every rank in the same frames); each call waits for all ranks,
// bounded by the job's timeout. Without other ranks (one process) the values stay as they are.
class PieceAgreement {
public:
    virtual ~PieceAgreement() = default;
    virtual const Bounds& brick() const = 0;
    virtual void maxima(std::vector<double>& values) = 0;
    virtual void sums(std::vector<double>& values) = 0;
};

// Computes its output for part of the data, so that a data-parallel rank (`strata run
// --distribute data`) reads, filters and holds only what its brick needs. Before the inputs
// run, the run gives every processor with this role the world box its output must cover: the
// rank's brick, grown by how far the processors after it read around each point of their own
// output (inputReach). A source then reads only the voxels that box needs (and says whether it
// could read them alone, or had to read the whole file and crop). The run uses the role only
// where every processor reading the output has it too, or is the view or the renderer; a
// processor without it (StreamTubes, ChargeVolume, a writer) gets whole inputs, and so does
// every processor before it.
class PieceRole {
public:
    virtual ~PieceRole() = default;
    virtual Processor& processor() = 0;
    // How far beyond a point of its output it reads its inputs, in world units, for data whose
    // finest voxel is `voxel` long (IsoSurface: two voxels, for the cells and the gradients).
    virtual double inputReach(double /*voxel*/) const { return 0.0; }
    // The world box its output must cover; nullopt: all of it (one process). A change makes
    // the processor run again.
    virtual void setRegion(const std::optional<Bounds>& /*region*/) {}
    // How the ranks agree on whole-data figures (null: one process); set with the region.
    virtual void setAgreement(PieceAgreement* /*agreement*/) {}
    // A source: the whole data's grid (geometry, format and components; no voxels), read from
    // the file's header where it can be, for the split into bricks before anything is read.
    // Null for a processor that is not a source.
    virtual std::shared_ptr<const Volume> wholeGrid() { return nullptr; }
    // Whether its volume output carries a style with its own value range (VolumeAppearance):
    // a renderer's default transfer function spans the whole data's value range, which no
    // rank knows from its piece, so a renderer takes pieces only from such a processor.
    virtual bool stylesVolumes() const { return false; }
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
    // Outputs whose bricks cannot be composited, with what they hold ("fragment counts"): a
    // data-parallel run refuses to start while one is read.
    struct Uncompositable {
        const OutportBase* port;
        std::string what;
    };
    virtual std::vector<Uncompositable> uncompositableOutports() const { return {}; }
    // Outputs each rank writes for its own brick instead (the deep image: its samples lie in
    // the brick's stretch of every ray, so a deep merge of the ranks' files is the whole
    // picture): the writers reading them run on every rank, each file named for its rank.
    virtual std::vector<const OutportBase*> perBrickOutports() const { return {}; }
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

// The names of the roles a processor has ("view", "frameWriter", "brickCompositor", "piece"), for
// the editor's page and Python.
std::vector<std::string> roleNames(const Processor& processor);

}  // namespace strata
