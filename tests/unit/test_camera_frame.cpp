// CameraFrame is the one derivation of a camera for the shaders (issue 11): the capture
// rasterises with worldToClip, the ray caster builds rays from eye, viewDir, imageRight and
// imageUp. A point the rasteriser puts at normalised device coordinates (x, y) must lie on the
// ray through (x, y), or meshes and volumes would not line up.

#include <gtest/gtest.h>

#include <random>

#include "render/camera_frame.h"

namespace strata {
namespace {

// Distance of `p` from the ray through normalised device coordinates `ndc`.
double distanceFromRay(const CameraFrame& frame, glm::dvec2 ndc, glm::dvec3 p) {
    glm::dvec3 origin, dir;
    if (frame.orthographic) {
        origin = frame.eye + ndc.x * frame.imageRight + ndc.y * frame.imageUp;
        dir = frame.viewDir;
    } else {
        origin = frame.eye;
        dir = glm::normalize(frame.viewDir + ndc.x * frame.imageRight + ndc.y * frame.imageUp);
    }
    const glm::dvec3 d = p - origin;
    return glm::length(d - glm::dot(d, dir) * dir);
}

TEST(CameraFrame, RaysPassThroughWhatTheRasteriserProjects) {
    std::mt19937 random(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (const auto projection :
         {Camera::Projection::Perspective, Camera::Projection::Orthographic}) {
        for (const glm::ivec2 size : {glm::ivec2(640, 480), glm::ivec2(31, 97), glm::ivec2(1, 1)}) {
            Camera camera;
            camera.projection = projection;
            camera.from = {3.0, -2.0, 7.0};
            camera.to = {0.5, 0.25, -1.0};
            camera.up = {0.1, 1.0, 0.2};  // not perpendicular to the view direction
            camera.fovY = 40.0;
            camera.height = 6.0;
            const CameraFrame frame = CameraFrame::of(camera, size);
            EXPECT_EQ(frame.orthographic, projection == Camera::Projection::Orthographic);
            EXPECT_NEAR(glm::length(frame.viewDir), 1.0, 1e-12);
            EXPECT_NEAR(glm::dot(frame.imageRight, frame.viewDir), 0.0, 1e-12);
            EXPECT_NEAR(glm::dot(frame.imageUp, frame.viewDir), 0.0, 1e-12);
            EXPECT_NEAR(glm::length(frame.imageRight) / glm::length(frame.imageUp),
                        double(size.x) / size.y, 1e-12);
            for (int i = 0; i < 100; ++i) {
                const glm::dvec3 p =
                    camera.to + 3.0 * glm::dvec3(unit(random), unit(random), unit(random));
                const glm::dvec4 clip = frame.worldToClip * glm::dvec4(p, 1.0);
                ASSERT_GT(clip.w, 0.0);
                const glm::dvec2 ndc = glm::dvec2(clip) / clip.w;
                EXPECT_LT(distanceFromRay(frame, ndc, p), 1e-9)
                    << (frame.orthographic ? "orthographic " : "perspective ") << size.x << "x"
                    << size.y << " point " << i;
            }
        }
    }
}

TEST(CameraFrame, ImageCornersAreTheViewVolumesCorners) {
    Camera camera;  // perspective, 30 degrees, looking down -z from (0, 0, 5)
    const CameraFrame frame = CameraFrame::of(camera, {200, 100});
    const double halfHeight = std::tan(glm::radians(15.0));
    EXPECT_NEAR(frame.imageUp.y, halfHeight, 1e-15);
    EXPECT_NEAR(frame.imageRight.x, 2.0 * halfHeight, 1e-15);
    EXPECT_EQ(frame.viewDir, glm::dvec3(0.0, 0.0, -1.0));
    EXPECT_EQ(frame.clipDistances, glm::dvec2(camera.nearPlane, camera.farPlane));
}

}  // namespace
}  // namespace strata
