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

}  // namespace strata
