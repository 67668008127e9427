#include "render/camera_frame.h"

#include <cmath>

namespace strata {

CameraFrame CameraFrame::of(const Camera& camera, glm::ivec2 size) {
    CameraFrame frame;
    const double aspect = double(size.x) / double(size.y);
    frame.worldToClip = camera.projectionMatrix(aspect) * camera.viewMatrix();
    frame.eye = camera.from;
    frame.viewDir = camera.direction();
    const glm::dvec3 right = glm::normalize(glm::cross(frame.viewDir, camera.up));
    const glm::dvec3 up = glm::cross(right, frame.viewDir);
    frame.orthographic = camera.projection == Camera::Projection::Orthographic;
    const double halfHeight =
        frame.orthographic ? camera.height / 2.0 : std::tan(glm::radians(camera.fovY) / 2.0);
    frame.imageRight = right * (halfHeight * aspect);
    frame.imageUp = up * halfHeight;
    frame.clipDistances = {camera.nearPlane, camera.farPlane};
    return frame;
}

void CameraFrame::setUniforms(const gl::Program& program) const {
    program.set("worldToClip", glm::mat4(worldToClip));
    program.set("eyeWorld", glm::vec3(eye));
    program.set("viewDirWorld", glm::vec3(viewDir));
    program.set("orthographic", orthographic ? 1 : 0);
    program.set("imageRightWorld", glm::vec3(imageRight));
    program.set("imageUpWorld", glm::vec3(imageUp));
    program.set("clipDistances", glm::vec2(clipDistances));
}

TileView TileView::of(const Camera& camera, glm::ivec2 frameSize, const TileRect& tile,
                      const gl::ViewportLimits& limits) {
    TileView view;
    view.frame = CameraFrame::of(camera, frameSize);
    const glm::ivec2 origin = -tile.origin;
    const bool shifted = frameSize.x <= limits.maxSize.x && frameSize.y <= limits.maxSize.y &&
                         origin.x >= limits.lowest && origin.y >= limits.lowest;
    if (shifted) {
        view.viewportOrigin = origin;
        view.viewportSize = frameSize;
        return view;
    }
    // Normalised device x of the frame, (x + 1) W / 2 - t = pixel on the tile's grid, mapped to
    // the tile's own [-1, 1]: x' = x W / w + (W - 2 t - w) / w, applied in clip space (times w).
    const glm::dvec2 whole(frameSize), size(tile.size), start(tile.origin);
    const glm::dvec2 scale = whole / size;
    const glm::dvec2 shift = (whole - 2.0 * start - size) / size;
    glm::dmat4 narrow(1.0);
    narrow[0][0] = scale.x;
    narrow[1][1] = scale.y;
    narrow[3][0] = shift.x;
    narrow[3][1] = shift.y;
    view.frame.worldToClip = narrow * view.frame.worldToClip;
    view.viewportOrigin = glm::ivec2(0);
    view.viewportSize = tile.size;
    return view;
}

void TileView::apply(const gl::Program& program) const {
    frame.setUniforms(program);
    gl::setViewport(viewportOrigin, viewportSize);
}

}  // namespace strata
