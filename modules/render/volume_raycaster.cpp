#include "render/volume_raycaster.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/packing.hpp>

#include "core/content_hash.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/strings.h"
#include "gl/state.h"
#include "glsl/raycast/raycast_constants.h"
#include "glsl/util/bindings.h"
#include "render/camera_frame.h"

namespace strata {
namespace {

// The std140 layout of VolumeParams in glsl/raycast/volumes.glsl.
struct VolumeParamsGpu {
    glm::mat4 worldToIndex;
    glm::vec4 boxMin;
    glm::vec4 boxMax;
    glm::vec4 invDims;
    glm::vec4 lookup;
    glm::uvec4 bricks;
    glm::uvec4 flags;
    glm::vec4 occupiedMin;
    glm::vec4 occupiedMax;
    glm::vec4 ownMin;
    glm::vec4 ownMax;
};
static_assert(sizeof(VolumeParamsGpu) == 224, "std140 layout of VolumeParams");

std::uint64_t contentHash(const Volume& v) {
    ContentHash h;
    h.add(static_cast<std::uint64_t>(v.dimensions.x));
    h.add(static_cast<std::uint64_t>(v.dimensions.y));
    h.add(static_cast<std::uint64_t>(v.dimensions.z));
    h.add(static_cast<std::uint64_t>(v.components));
    h.add(static_cast<std::uint64_t>(v.format));
    h.add(v.bytes.data(), v.bytes.size());
    return h.value();
}

double component(const Volume& v, std::size_t index) {
    switch (v.format) {
        case VoxelFormat::Float32: {
            float f;
            std::memcpy(&f, v.bytes.data() + index * 4, 4);
            return f;
        }
        case VoxelFormat::UInt8:
            return v.bytes[index];
        case VoxelFormat::UInt16: {
            std::uint16_t u;
            std::memcpy(&u, v.bytes.data() + index * 2, 2);
            return u;
        }
    }
    return 0.0;
}

std::string volumeWho(const std::string& who, const std::string& source) {
    return who + ": volume '" + source + "'";
}

}  // namespace

void checkSampledScalar(const Volume& volume, VolumeStyle::Scalar scalar, const std::string& who) {
    const int c = volume.components;
    const std::string name(volumeScalarName(scalar));
    if (c == 1 && scalar != VolumeStyle::Scalar::Value) {
        throw Error(who + " has 1 component; scalar '" + name +
                    "' needs a vector volume (use 'value')");
    }
    if (c > 1 && scalar == VolumeStyle::Scalar::Value) {
        throw Error(who + " has " + std::to_string(c) +
                    " components; pick the scalar to show (VolumeAppearance scalar: magnitude, "
                    "x, y or z)");
    }
    const int index = scalar == VolumeStyle::Scalar::X   ? 0
                      : scalar == VolumeStyle::Scalar::Y ? 1
                      : scalar == VolumeStyle::Scalar::Z ? 2
                                                         : -1;
    if (index >= c) {
        throw Error(who + " has " + std::to_string(c) + " components; there is no component '" +
                    name + "'");
    }
}

namespace {

// The sampled scalar of voxel v (sampledScalars' value), computed where it is needed, so that a
// brick of a large volume converts only its own voxels.
float sampledScalar(const Volume& volume, VolumeStyle::Scalar scalar, std::size_t v) {
    const std::size_t c = static_cast<std::size_t>(volume.components);
    if (scalar == VolumeStyle::Scalar::Magnitude) {
        double sum = 0;
        for (std::size_t k = 0; k < c; ++k) {
            const double x = component(volume, v * c + k);
            sum += x * x;
        }
        return static_cast<float>(std::sqrt(sum));
    }
    const std::size_t pick = scalar == VolumeStyle::Scalar::Y   ? 1
                             : scalar == VolumeStyle::Scalar::Z ? 2
                                                                : 0;
    return static_cast<float>(component(volume, v * c + pick));
}

}  // namespace

std::vector<float> sampledScalars(const Volume& volume, VolumeStyle::Scalar scalar,
                                  const std::string& who) {
    checkSampledScalar(volume, scalar, who);
    const std::size_t n = volume.voxelCount();
    std::vector<float> out(n);
    for (std::size_t v = 0; v < n; ++v)
        out[v] = sampledScalar(volume, scalar, v);
    return out;
}

VolumeStyle defaultVolumeStyle(glm::dvec2 range) {
    VolumeStyle style;
    if (!(range.y > range.x))
        range.y = range.x + 1.0;
    style.transferFunction.range = range;
    style.transferFunction.points = {{range.x, {1.0, 1.0, 1.0, 0.0}},
                                     {range.y, {1.0, 1.0, 1.0, 1.0}}};
    return style;
}

void setClipBoxUniforms(const gl::Program& program, const Bounds& clipBox) {
    program.set("clipEnabled", clipBox.empty() ? 0 : 1);
    if (!clipBox.empty()) {
        program.set("clipMinWorld", glm::vec3(clipBox.min));
        program.set("clipMaxWorld", glm::vec3(clipBox.max));
    }
}

void clipBoxVoxels(const Volume& volume, const Bounds& clipBox, int ghost, glm::ivec3& lo,
                   glm::ivec3& hi) {
    const VoxelBox box = volume.voxelsCovering(clipBox, ghost);
    lo = box.lo;
    hi = box.hi;
}

double referenceLength(const Volume& volume) {
    const glm::dmat4 m = volume.indexToWorld();
    return std::cbrt(std::abs(glm::determinant(glm::dmat3(m))));
}

// What stays on the GPU (and the CPU-side brick ranges) from frame to frame.
struct VolumeRaycaster::GpuVolume {
    std::weak_ptr<const Volume> source;
    std::uint64_t hash = 0;
    VolumeStyle::Scalar scalar = VolumeStyle::Scalar::Value;
    glm::ivec3 cropLo{0};  // the voxels of the volume on the GPU: cropLo + [0, dims)
    glm::ivec3 dims{0};
    gl::Texture3D texture;
    bool validity = false;  // RG32F: g = 1 for finite voxels, 0 for NaN/Inf ones
    std::size_t nonFinite = 0;
    glm::dvec2 range{0.0};  // of the finite sampled values
    glm::ivec3 bricks{1};
    std::vector<float> brickMin, brickMax;  // finite values per brick; min > max: none
    float valueScale = 1.0f;  // value = texel * valueScale (255, 65535: normalised textures)
    std::size_t texelBytes = 4;
    FloatVoxels mode = FloatVoxels::Auto;  // what it was uploaded for
    bool half = false;                     // R16F (RG16F with validity)
    bool used = false;
};

namespace {

// The voxels cropLo + [0, cropDims) of a one-component volume stored as T, x fastest.
template <class T>
std::vector<T> croppedVoxels(const T* all, glm::ivec3 dims, glm::ivec3 cropLo,
                             glm::ivec3 cropDims) {
    std::vector<T> out(std::size_t(cropDims.x) * cropDims.y * cropDims.z);
    for (int z = 0; z < cropDims.z; ++z) {
        for (int y = 0; y < cropDims.y; ++y) {
            const std::size_t from =
                (std::size_t(z + cropLo.z) * dims.y + std::size_t(y + cropLo.y)) * dims.x +
                std::size_t(cropLo.x);
            std::copy_n(
                all + from, cropDims.x,
                out.begin() + std::ptrdiff_t((std::size_t(z) * cropDims.y + y) * cropDims.x));
        }
    }
    return out;
}

}  // namespace

// Brick b of an axis covers index points [b B, (b + 1) B], so the voxels its samples
// interpolate are b B .. min((b + 1) B, dims - 1). `value(i)` is voxel i's value in data units,
// `finite(i)` whether it counts.
template <class Value, class Finite>
void VolumeRaycaster::brickRanges(GpuVolume& g, Value value, Finite finite) {
    const glm::ivec3 d = g.dims;
    const int B = STRATA_BRICK_SIZE;
    for (int a = 0; a < 3; ++a)
        g.bricks[a] = std::max(1, (d[a] - 1 + B - 1) / B);
    const std::size_t brickCount = std::size_t(g.bricks.x) * g.bricks.y * g.bricks.z;
    g.brickMin.assign(brickCount, std::numeric_limits<float>::infinity());
    g.brickMax.assign(brickCount, -std::numeric_limits<float>::infinity());
    for (int bz = 0; bz < g.bricks.z; ++bz) {
        for (int by = 0; by < g.bricks.y; ++by) {
            for (int bx = 0; bx < g.bricks.x; ++bx) {
                const std::size_t b = (std::size_t(bz) * g.bricks.y + by) * g.bricks.x + bx;
                float mn = g.brickMin[b], mx = g.brickMax[b];
                for (int z = bz * B; z <= std::min((bz + 1) * B, d.z - 1); ++z) {
                    for (int y = by * B; y <= std::min((by + 1) * B, d.y - 1); ++y) {
                        const std::size_t row = (std::size_t(z) * d.y + y) * d.x;
                        for (int x = bx * B; x <= std::min((bx + 1) * B, d.x - 1); ++x) {
                            if (!finite(row + x))
                                continue;
                            mn = std::min(mn, value(row + x));
                            mx = std::max(mx, value(row + x));
                        }
                    }
                }
                g.brickMin[b] = mn;
                g.brickMax[b] = mx;
            }
        }
    }
}

// 8- and 16-bit scalars stay 8 and 16 bits on the GPU: a normalised texture (R8, R16) whose
// texel t stands for the value t * valueScale (255 or 65535), which the lookup folds in. Every
// integer voxel is exact at its sample; between samples the filter interpolates the normalised
// values (R16 in float on llvmpipe; R8 in fixed point there and on GPUs, within the bound in
// docs/volumes.md). No voxel can be NaN, so there is no validity channel.
template <class T>
void VolumeRaycaster::uploadNative(GpuVolume& g, const Volume& v, GLenum internalFormat,
                                   GLenum type) {
    const T* all = reinterpret_cast<const T*>(v.bytes.data());
    g.valueScale = float(std::numeric_limits<T>::max());
    g.texelBytes = sizeof(T);
    const glm::ivec3 d = g.dims;
    g.texture = gl::Texture3D(d.x, d.y, d.z, internalFormat);
    std::vector<T> cropped;
    const T* texels = all;
    if (d != v.dimensions) {
        cropped = croppedVoxels(all, v.dimensions, g.cropLo, d);
        texels = cropped.data();
    }
    g.texture.upload(GL_RED, type, static_cast<const void*>(texels));
    brickRanges(
        g, [&](std::size_t i) { return float(texels[i]); }, [](std::size_t) { return true; });
}

namespace {

// One channel of texels, or with validity two (the value, and `one` or 0 for a finite or a
// NaN/Inf voxel), uploaded as `type` (GL_FLOAT, GL_HALF_FLOAT).
template <class T>
void uploadChannels(gl::Texture3D& texture, const std::vector<T>& values,
                    const std::vector<std::uint8_t>& finite, bool validity, T one, GLenum type) {
    if (!validity) {
        texture.upload(GL_RED, type, static_cast<const void*>(values.data()));
        return;
    }
    std::vector<T> texels(2 * values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
        texels[2 * i] = values[i];
        texels[2 * i + 1] = finite[i] ? one : T(0);
    }
    texture.upload(GL_RG, type, static_cast<const void*>(texels.data()));
}

}  // namespace

// Any other volume as floats of the sampled scalar (the magnitude or a component of a vector
// volume); NaN/Inf voxels are stored as 0 with a validity channel (RG32F, RG16F). 16-bit
// floats (setFloatVoxels): every value rounded to the nearest half by glm::packHalf1x16 on the
// CPU, so the brick ranges of empty-space skipping are those of the texels the GPU filters.
// (Only the texture's voxels are converted and held.)
void VolumeRaycaster::uploadFloat(GpuVolume& g, const Volume& v, FloatVoxels mode,
                                  const std::string& who) {
    const glm::ivec3 d = g.dims;
    std::vector<float> values(std::size_t(d.x) * d.y * d.z);
    for (int z = 0; z < d.z; ++z) {
        for (int y = 0; y < d.y; ++y) {
            const std::size_t from =
                (std::size_t(z + g.cropLo.z) * v.dimensions.y + std::size_t(y + g.cropLo.y)) *
                    v.dimensions.x +
                std::size_t(g.cropLo.x);
            float* row = values.data() + (std::size_t(z) * d.y + y) * d.x;
            for (int x = 0; x < d.x; ++x)
                row[x] = sampledScalar(v, g.scalar, from + std::size_t(x));
        }
    }
    std::vector<std::uint8_t> finite(values.size(), 1);
    bool anyNonFinite = false;
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (!std::isfinite(values[i])) {
            finite[i] = 0;
            values[i] = 0.0f;
            anyNonFinite = true;
        }
    }
    g.validity = anyNonFinite;
    std::vector<std::uint16_t> halves;
    bool half = false;
    if (mode != FloatVoxels::Float32) {
        halves.resize(values.size());
        bool exact = true;
        float largest = 0.0f;
        for (std::size_t i = 0; i < values.size(); ++i) {
            halves[i] = glm::packHalf1x16(values[i]);
            exact = exact && glm::unpackHalf1x16(halves[i]) == values[i];
            largest = std::max(largest, std::abs(values[i]));
        }
        if (mode == FloatVoxels::Float16 && largest > 65504.0f) {
            throw Error(who + ": floatVoxels float16 cannot hold the value " +
                        formatNumber(largest) +
                        " (16-bit floats end at 65504); use auto or float32");
        }
        half = exact || mode == FloatVoxels::Float16;
    }
    g.half = half;
    g.texelBytes = (half ? 2 : 4) * (g.validity ? 2 : 1);
    g.texture =
        gl::Texture3D(d.x, d.y, d.z,
                      half ? (g.validity ? GL_RG16F : GL_R16F) : (g.validity ? GL_RG32F : GL_R32F));
    if (half) {
        uploadChannels(g.texture, halves, finite, g.validity, glm::packHalf1x16(1.0f),
                       GL_HALF_FLOAT);
        for (std::size_t i = 0; i < values.size(); ++i)
            values[i] = glm::unpackHalf1x16(halves[i]);  // what the GPU filters
    } else {
        uploadChannels(g.texture, values, finite, g.validity, 1.0f, GL_FLOAT);
    }
    brickRanges(
        g, [&](std::size_t i) { return values[i]; }, [&](std::size_t i) { return finite[i] != 0; });
}

namespace {

// Whether values in [lo, hi] can show under a style: a range is clear when every table entry it
// can reach, one entry either side for the filtering's rounding, has opacity 0 (or the style's
// opacityScale is 0). Used for the bricks of empty-space skipping and for whole volume bricks.
class TableOpacity {
public:
    TableOpacity(const std::vector<glm::vec4>& row, const VolumeStyle& style)
        : range_(style.transferFunction.range),
          scale_(style.opacityScale),
          nonZero_(STRATA_TF_WIDTH + 1, 0) {
        for (int k = 0; k < STRATA_TF_WIDTH; ++k)
            nonZero_[k + 1] = nonZero_[k] + (row[std::size_t(k)].a > 0.0f);
    }
    // lo > hi (no finite value) is clear.
    bool reaches(double lo, double hi) const {
        if (!(lo <= hi) || !(scale_ > 0.0))
            return false;
        const int k0 = std::max(0, int(std::floor(entry(lo))) - 1);
        const int k1 = std::min(STRATA_TF_WIDTH - 1, int(std::ceil(entry(hi))) + 1);
        return nonZero_[std::size_t(k1) + 1] - nonZero_[std::size_t(k0)] > 0;
    }

private:
    double entry(double value) const {
        const double u = std::clamp((value - range_.x) / (range_.y - range_.x), 0.0, 1.0);
        return u * (STRATA_TF_WIDTH - 1);
    }
    glm::dvec2 range_;
    double scale_;
    std::vector<int> nonZero_;
};

// The finite sampled values' range over the voxels [lo, hi] (min > max: none), and how many
// are not finite.
glm::dvec2 boxValueRange(const Volume& v, VolumeStyle::Scalar scalar, glm::ivec3 lo, glm::ivec3 hi,
                         std::size_t& nonFinite) {
    double mn = std::numeric_limits<double>::infinity(), mx = -mn;
    for (int z = lo.z; z <= hi.z; ++z) {
        for (int y = lo.y; y <= hi.y; ++y) {
            const std::size_t row = (std::size_t(z) * v.dimensions.y + y) * v.dimensions.x;
            for (int x = lo.x; x <= hi.x; ++x) {
                const double s = sampledScalar(v, scalar, row + std::size_t(x));
                if (std::isfinite(s)) {
                    mn = std::min(mn, s);
                    mx = std::max(mx, s);
                } else {
                    ++nonFinite;
                }
            }
        }
    }
    return {mn, mx};
}

// The whole volume's range of finite values (0, 0 when there are none).
glm::dvec2 wholeValueRange(const Volume& v, VolumeStyle::Scalar scalar, std::size_t& nonFinite) {
    const glm::dvec2 r = boxValueRange(v, scalar, glm::ivec3(0), v.dimensions - 1, nonFinite);
    return r.x <= r.y ? r : glm::dvec2(0.0);
}

}  // namespace

// One brick of a volume: the index points it casts (boxes of neighbouring bricks share a face)
// and the voxels its texture holds (the box with kGhostVoxels around it, inside the crop).
struct VolumeRaycaster::BrickRange {
    glm::ivec3 boxLo, boxHi, textureLo, textureHi;
    glm::ivec3 cropLo, cropHi;  // the whole volume's voxels that are cast
    bool split = false;         // one of several bricks
};

// The bricks of the voxels [lo, hi]: halved along their longest axis until every texture is at
// most `maxAxis` voxels long on each axis and `maxBytes` large. Throws Error naming `who` when
// a brick cannot be split further.
std::vector<VolumeRaycaster::BrickRange> VolumeRaycaster::volumeBricks(glm::ivec3 lo, glm::ivec3 hi,
                                                                       int maxAxis, double maxBytes,
                                                                       double bytesPerVoxel,
                                                                       const std::string& who) {
    const int ghost = kGhostVoxels;
    const auto texture = [&](BrickRange& b) {
        b.textureLo = glm::max(lo, b.boxLo - ghost);
        b.textureHi = glm::min(hi, b.boxHi + ghost);
    };
    const auto fits = [&](const BrickRange& b) {
        const glm::ivec3 e = b.textureHi - b.textureLo + 1;
        return e.x <= maxAxis && e.y <= maxAxis && e.z <= maxAxis &&
               double(e.x) * e.y * e.z * bytesPerVoxel <= maxBytes;
    };
    std::vector<BrickRange> done, todo(1);
    todo[0].boxLo = lo;
    todo[0].boxHi = hi;
    texture(todo[0]);
    while (!todo.empty()) {
        BrickRange b = todo.back();
        todo.pop_back();
        if (fits(b)) {
            done.push_back(b);
            continue;
        }
        const glm::ivec3 extent = b.boxHi - b.boxLo;
        const int a = extent.x >= extent.y && extent.x >= extent.z ? 0
                      : extent.y >= extent.z                       ? 1
                                                                   : 2;
        if (extent[a] < 2 || done.size() + todo.size() >= STRATA_MAX_VOLUMES) {
            throw Error(who + ": cannot split the volume into bricks of at most " +
                        std::to_string(maxAxis) + " voxels per axis and " +
                        formatNumber(maxBytes / (1024.0 * 1024.0)) + " MiB (at most " +
                        std::to_string(STRATA_MAX_VOLUMES) +
                        " bricks and volumes are cast together; raise brickMegabytes)");
        }
        BrickRange first = b, second = b;
        const int middle = (b.boxLo[a] + b.boxHi[a]) / 2;
        first.boxHi[a] = middle;
        second.boxLo[a] = middle;
        texture(first);
        texture(second);
        todo.push_back(second);
        todo.push_back(first);
    }
    for (BrickRange& b : done) {
        b.cropLo = lo;
        b.cropHi = hi;
        b.split = done.size() > 1;
    }
    return done;
}

VolumeRaycaster::VolumeRaycaster() = default;
VolumeRaycaster::~VolumeRaycaster() = default;

VolumeRaycaster::GpuVolume& VolumeRaycaster::upload(const RaycastInput& input,
                                                    VolumeStyle::Scalar scalar, glm::ivec3 cropLo,
                                                    glm::ivec3 cropHi, const std::string& who,
                                                    VolumeFacts& facts) {
    const Volume& v = *input.volume;
    const glm::ivec3 cropDims = cropHi - cropLo + 1;
    for (auto& g : cache_) {
        if (g->scalar == scalar && g->source.lock() == input.volume && g->cropLo == cropLo &&
            g->dims == cropDims && g->mode == floatVoxels_)
            return *g;
    }
    if (!facts.hash)
        facts.hash = contentHash(v);  // once per volume, however many bricks it has
    const std::uint64_t hash = *facts.hash;
    for (auto& g : cache_) {
        if (g->scalar == scalar && g->hash == hash && g->cropLo == cropLo && g->dims == cropDims &&
            g->mode == floatVoxels_) {
            g->source = input.volume;
            return *g;
        }
    }

    auto g = std::make_unique<GpuVolume>();
    g->source = input.volume;
    g->hash = hash;
    g->scalar = scalar;
    g->cropLo = cropLo;
    g->dims = cropDims;
    const std::string vwho = volumeWho(who, input.source);
    checkSampledScalar(v, scalar, vwho);
    // The value range (a style-less volume's default transfer function) and the NaN count are
    // the whole volume's, so that every brick (of a split volume, of a data-parallel render)
    // classifies alike: read once per volume, without a copy, and warned about once.
    if (!facts.range) {
        std::size_t nonFinite = 0;
        facts.range = wholeValueRange(v, scalar, nonFinite);
        facts.nonFinite = nonFinite;
        if (nonFinite > 0) {
            Log::warn(who, "volume '" + input.source + "': " + std::to_string(nonFinite) +
                               " voxels are NaN or Inf; they are rendered as empty");
        }
    }
    g->range = *facts.range;
    g->nonFinite = facts.nonFinite;
    if (v.components == 1 && scalar == VolumeStyle::Scalar::Value &&
        v.format == VoxelFormat::UInt8) {
        uploadNative<std::uint8_t>(*g, v, GL_R8, GL_UNSIGNED_BYTE);
    } else if (v.components == 1 && scalar == VolumeStyle::Scalar::Value &&
               v.format == VoxelFormat::UInt16) {
        uploadNative<std::uint16_t>(*g, v, GL_R16, GL_UNSIGNED_SHORT);
    } else {
        uploadFloat(*g, v, floatVoxels_, vwho);
    }
    g->mode = floatVoxels_;
    ++uploads_;
    cache_.push_back(std::move(g));
    return *cache_.back();
}

void VolumeRaycaster::prepare(const std::vector<RaycastInput>& inputs, const std::string& who,
                              const Bounds& clipBox) {
    frame_.clear();
    uploads_ = 0;
    nonFinite_ = 0;
    volumesCast_ = 0;
    clearBricks_ = 0;
    for (auto& g : cache_)
        g->used = false;
    for (KnownRange& k : brickValueRanges_)
        k.used = false;
    for (const RaycastInput& input : inputs) {
        const Volume& v = *input.volume;
        const std::string vwho = volumeWho(who, input.source);
        if (v.dimensions.x < 1 || v.dimensions.y < 1 || v.dimensions.z < 1) {
            if (warned_.insert(input.source).second) {
                Log::warn(who, "volume '" + input.source + "' has no voxels (" +
                                   std::to_string(v.dimensions.x) + "x" +
                                   std::to_string(v.dimensions.y) + "x" +
                                   std::to_string(v.dimensions.z) + "); nothing to ray cast");
            }
            continue;
        }
        v.validate(vwho);
        const VolumeStyle::Scalar scalar = v.style ? v.style->scalar : VolumeStyle::Scalar::Value;
        checkSampledScalar(v, scalar, vwho);
        if (v.style) {
            v.style->transferFunction.validate(vwho);
            if (!(v.style->samplingRate > 0.0 && std::isfinite(v.style->samplingRate))) {
                throw Error(vwho + ": samplingRate " + formatNumber(v.style->samplingRate) +
                            " must be positive");
            }
            if (!(v.style->opacityScale >= 0.0 && std::isfinite(v.style->opacityScale))) {
                throw Error(vwho + ": opacityScale " + formatNumber(v.style->opacityScale) +
                            " must be 0 or more");
            }
        }
        const double h = referenceLength(v);
        if (!(h > 0.0 && std::isfinite(h))) {
            throw Error(vwho + ": its index-to-world transform is singular (spacing " +
                        formatNumber(v.spacing.x) + ", " + formatNumber(v.spacing.y) + ", " +
                        formatNumber(v.spacing.z) + ")");
        }
        glm::ivec3 cropLo, cropHi;
        clipBoxVoxels(v, clipBox, kGhostVoxels, cropLo, cropHi);
        if (glm::any(glm::greaterThan(cropLo, cropHi)))
            continue;  // outside the clip box: nothing of it is cast
        // A crop that keeps nearly all of the volume (a data-parallel rank's piece, a few
        // voxels larger than its brick) would only add a copy of it to the peak memory: the
        // whole volume is cast instead, its rays cut to the clip box all the same.
        const glm::dvec3 kept = glm::dvec3(cropHi - cropLo + 1), all = glm::dvec3(v.dimensions);
        if (kept.x * kept.y * kept.z >= kWholeCropShare * (all.x * all.y * all.z)) {
            cropLo = glm::ivec3(0);
            cropHi = v.dimensions - 1;
        }
        const bool native = v.components == 1 && scalar == VolumeStyle::Scalar::Value &&
                            v.format != VoxelFormat::Float32;
        const std::vector<BrickRange> bricks =
            volumeBricks(cropLo, cropHi, gl::max3DTextureSize(), brickBudget_,
                         native                                 ? double(voxelFormatBytes(v.format))
                         : floatVoxels_ == FloatVoxels::Float16 ? 2.0
                                                                : 4.0,
                         vwho);
        // A brick of a styled volume whose values all map to opacity 0 is never uploaded: no
        // step samples it (the other bricks sample only their own boxes).
        std::optional<TableOpacity> opacity;
        if (v.style && bricks.size() > 1)
            opacity.emplace(v.style->transferFunction.table(STRATA_TF_WIDTH), *v.style);
        bool counted = false;
        VolumeFacts facts;
        for (std::size_t b = 0; b < bricks.size(); ++b) {
            if (opacity) {
                const glm::dvec2 r = brickValueRange(input, scalar, bricks[b]);
                if (!opacity->reaches(r.x, r.y)) {
                    ++clearBricks_;
                    continue;
                }
            }
            addBrick(input, scalar, bricks[b], b, who, facts, counted);
        }
        volumesCast_ += counted ? 1 : 0;
    }
    finishPrepare(who);
}

void VolumeRaycaster::addBrick(const RaycastInput& input, VolumeStyle::Scalar scalar,
                               const BrickRange& brick, std::size_t index, const std::string& who,
                               VolumeFacts& facts, bool& counted) {
    const Volume& v = *input.volume;
    {
        GpuVolume& g = upload(input, scalar, brick.textureLo, brick.textureHi, who, facts);
        g.used = true;
        if (!counted)
            nonFinite_ += g.nonFinite;  // the whole volume's count, once
        counted = true;
        FrameVolume f{&g, input.volume, v.style ? *v.style : defaultVolumeStyle(g.range),
                      input.source, 0};
        // The index points the whole volume casts (its events) and those this brick samples,
        // in its texture's index; an axis with a single sample is a slab one spacing thick.
        f.split = brick.split;
        for (int a = 0; a < 3; ++a) {
            const float origin = float(brick.textureLo[a]);
            f.boxLo[a] = float(brick.cropLo[a]) - origin;
            f.boxHi[a] = float(brick.cropHi[a]) - origin;
            f.ownLo[a] = brick.boxLo[a] == brick.cropLo[a] ? f.boxLo[a] - 1.0f
                                                           : float(brick.boxLo[a]) - origin;
            f.ownHi[a] = brick.boxHi[a] == brick.cropHi[a] ? f.boxHi[a] + 1.0f
                                                           : float(brick.boxHi[a]) - origin;
            if (v.dimensions[a] == 1) {
                f.boxLo[a] = -0.5f;
                f.boxHi[a] = 0.5f;
                f.ownLo[a] = -1.5f;
                f.ownHi[a] = 1.5f;
            }
        }
        // The canonical order: by everything that makes the volume look as it does.
        ContentHash key;
        key.add(g.hash);
        key.add(static_cast<std::uint64_t>(scalar));
        key.add(f.style.samplingRate);
        key.add(f.style.opacityScale);
        key.add(static_cast<std::uint64_t>(f.style.shading));
        key.add(f.style.transferFunction.range.x);
        key.add(f.style.transferFunction.range.y);
        for (const auto& p : f.style.transferFunction.points) {
            key.add(p.value);
            for (int c = 0; c < 4; ++c)
                key.add(p.color[c]);
        }
        const glm::dmat4 m = v.indexToWorld();
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                key.add(m[c][r]);
        key.add(static_cast<std::uint64_t>(index));
        f.orderKey = key.value();
        f.brick = index;
        frame_.push_back(std::move(f));
    }
}

// The value range of a brick's box, scanned once per volume object and box: prepare() runs
// every frame, and a camera move must not read a large volume's voxels again.
glm::dvec2 VolumeRaycaster::brickValueRange(const RaycastInput& input, VolumeStyle::Scalar scalar,
                                            const BrickRange& brick) {
    for (KnownRange& k : brickValueRanges_) {
        if (k.scalar == scalar && k.boxLo == brick.boxLo && k.boxHi == brick.boxHi &&
            k.source.lock() == input.volume) {
            k.used = true;
            return k.range;
        }
    }
    std::size_t nonFinite = 0;
    const glm::dvec2 range =
        boxValueRange(*input.volume, scalar, brick.boxLo, brick.boxHi, nonFinite);
    brickValueRanges_.push_back({input.volume, scalar, brick.boxLo, brick.boxHi, range, true});
    return range;
}

void VolumeRaycaster::finishPrepare(const std::string& who) {
    std::erase_if(cache_, [](const auto& g) { return !g->used; });
    std::erase_if(brickValueRanges_, [](const KnownRange& k) { return !k.used; });
    if (frame_.size() > STRATA_MAX_VOLUMES) {
        throw Error(who + ": " + std::to_string(frame_.size()) + " volumes connected, at most " +
                    std::to_string(STRATA_MAX_VOLUMES) + " are cast together");
    }
    std::stable_sort(frame_.begin(), frame_.end(), [](const FrameVolume& a, const FrameVolume& b) {
        return a.orderKey < b.orderKey;
    });
    if (frame_.empty())
        return;

    const int n = count();
    if (transferFunctions_.height() != n) {
        transferFunctions_ = gl::Texture2D(STRATA_TF_WIDTH, n, GL_RGBA32F);
        transferFunctions_.setFilter(GL_LINEAR, GL_LINEAR);
    }
    std::vector<glm::vec4> rows;
    std::vector<VolumeParamsGpu> params(frame_.size());
    std::vector<std::uint8_t> bits;  // per brick: 1 when not empty
    for (int i = 0; i < n; ++i) {
        const FrameVolume& f = frame_[std::size_t(i)];
        const GpuVolume& g = *f.gpu;
        const Volume& v = *f.volume;
        const TransferFunction& tf = f.style.transferFunction;
        const std::vector<glm::vec4> row = tf.table(STRATA_TF_WIDTH);
        rows.insert(rows.end(), row.begin(), row.end());

        const double h = referenceLength(v);
        VolumeParamsGpu& p = params[std::size_t(i)];
        // A cropped volume's index 0 is voxel cropLo of the whole one.
        p.worldToIndex = glm::mat4(glm::translate(glm::dmat4(1.0), -glm::dvec3(g.cropLo)) *
                                   glm::inverse(v.indexToWorld()));
        const glm::vec3 lo = f.boxLo, hi = f.boxHi;
        p.ownMin = glm::vec4(f.ownLo, 0.0f);
        p.ownMax = glm::vec4(f.ownHi, 0.0f);
        p.boxMin = glm::vec4(lo, float(h / f.style.samplingRate));
        p.boxMax = glm::vec4(hi, float(f.style.opacityScale / h));
        p.invDims = glm::vec4(1.0f / glm::vec3(g.dims), (float(i) + 0.5f) / float(n));
        // In texel units: value = texel * valueScale (1 for float textures).
        p.lookup = glm::vec4(float(tf.range.x / g.valueScale),
                             float(g.valueScale / (tf.range.y - tf.range.x)), 0.0f, 0.0f);
        p.flags =
            glm::uvec4(f.style.shading ? 1u : 0u, g.validity ? 1u : 0u, f.split ? 1u : 0u, 0u);

        const TableOpacity opacity(row, f.style);
        const std::size_t brickCount = g.brickMin.size();
        const std::uint32_t first = static_cast<std::uint32_t>(bits.size());
        bits.resize(bits.size() + brickCount, 0u);
        glm::ivec3 occupiedLo(std::numeric_limits<int>::max()), occupiedHi(-1);
        for (std::size_t b = 0; b < brickCount; ++b) {
            const bool occupied = opacity.reaches(g.brickMin[b], g.brickMax[b]);
            bits[first + b] = occupied ? 1u : 0u;
            if (occupied) {
                const glm::ivec3 brick(int(b % std::size_t(g.bricks.x)),
                                       int(b / std::size_t(g.bricks.x) % std::size_t(g.bricks.y)),
                                       int(b / (std::size_t(g.bricks.x) * g.bricks.y)));
                occupiedLo = glm::min(occupiedLo, brick);
                occupiedHi = glm::max(occupiedHi, brick);
            }
        }
        // The index box of the non-empty bricks (brick b spans [b B, (b + 1) B]; the first and
        // last bricks of an axis reach past the volume's box, as in brickExit, or to the face
        // this brick of a split volume shares), or an empty box.
        if (occupiedHi.x >= 0) {
            glm::vec3 bl, bh;
            for (int a = 0; a < 3; ++a) {
                bl[a] = occupiedLo[a] == 0 ? f.ownLo[a] : float(occupiedLo[a] * STRATA_BRICK_SIZE);
                bh[a] = occupiedHi[a] == g.bricks[a] - 1
                            ? f.ownHi[a]
                            : float((occupiedHi[a] + 1) * STRATA_BRICK_SIZE);
            }
            p.occupiedMin = glm::vec4(bl, 0.0f);
            p.occupiedMax = glm::vec4(bh, 0.0f);
        } else {
            p.occupiedMin = glm::vec4(1.0f, 1.0f, 1.0f, 0.0f);
            p.occupiedMax = glm::vec4(0.0f);
        }
        p.bricks = glm::uvec4(glm::uvec3(g.bricks), first);
    }
    transferFunctions_.upload(GL_RGBA, GL_FLOAT, rows);
    params_.allocate(params);
    const int occupancyRows =
        std::max<int>(1, int((bits.size() + STRATA_OCCUPANCY_WIDTH - 1) / STRATA_OCCUPANCY_WIDTH));
    bits.resize(std::size_t(occupancyRows) * STRATA_OCCUPANCY_WIDTH, 0u);
    if (occupancy_.height() != occupancyRows)
        occupancy_ = gl::Texture2D(STRATA_OCCUPANCY_WIDTH, occupancyRows, GL_R8UI);
    occupancy_.upload(GL_RED_INTEGER, GL_UNSIGNED_BYTE, bits);
    if (counters_.size() == 0)
        counters_.allocate(STRATA_VOLUME_STAT_WORDS * 4);
    counters_.clear(0);  // every tile's rays add to them
}

void VolumeRaycaster::bind(const gl::Program& program, const FragmentList& list, bool jitter,
                           unsigned jitterSeed) {
    transferFunctions_.bindTexture(STRATA_TEXTURE_TRANSFER_FUNCTIONS);
    for (std::size_t i = 0; i < frame_.size(); ++i) {
        frame_[i].gpu->texture.bindTexture(STRATA_TEXTURE_VOLUMES + static_cast<GLuint>(i));
    }
    params_.bindBase(GL_UNIFORM_BUFFER, STRATA_UNIFORMS_VOLUMES);
    occupancy_.bindTexture(STRATA_TEXTURE_VOLUME_OCCUPANCY);
    counters_.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_VOLUME_STATS);

    // The rays of glsl/raycast/volumes.glsl, from the same camera frame the capture used, cut
    // to the same clip box.
    CameraFrame::of(list.camera, list.frameSize).setUniforms(program);
    setClipBoxUniforms(program, list.clipBox);
    program.set("jitterEnabled", jitter ? 1 : 0);
    program.set("jitterSeed", jitterSeed);
}

Json VolumeRaycaster::statistics() const {
    Json j = Json::object();
    // Volumes cast, and the bricks they were split into (one each when none was split).
    j["volumes"] = volumesCast_;
    j["volumeBricks"] = frame_.size();
    j["volumeClearBricks"] = clearBricks_;  // bricks under a clear transfer function, not uploaded
    j["volumeUploads"] = uploads_;
    j["nonFiniteVoxels"] = nonFinite_;
    std::size_t bytes = 0;
    for (const auto& g : cache_)
        bytes += g->texture.width() * std::size_t(g->texture.height()) * g->texture.depth() *
                 g->texelBytes;
    j["volumeTextureBytes"] = bytes;
    std::size_t halves = 0;
    for (const FrameVolume& f : frame_)
        halves += f.gpu->half ? 1 : 0;
    j["volumeHalfFloatBricks"] = halves;  // bricks (volumes) on the GPU as 16-bit floats
    // The voxels this frame's volumes have on the GPU (cropped to a clip box when there is one).
    std::size_t voxels = 0;
    for (const FrameVolume& f : frame_)
        voxels += std::size_t(f.gpu->dims.x) * f.gpu->dims.y * f.gpu->dims.z;
    j["volumeVoxels"] = voxels;
    if (!frame_.empty()) {
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
        std::uint32_t words[STRATA_VOLUME_STAT_WORDS] = {};
        counters_.download(words, sizeof(words));
        j["volumeSamples"] = words[STRATA_VOLUME_STAT_SAMPLES];
        j["volumeSkippedSteps"] = words[STRATA_VOLUME_STAT_SKIPPED];
        j["volumeRays"] = words[STRATA_VOLUME_STAT_RAYS];
    }
    return j;
}

}  // namespace strata
