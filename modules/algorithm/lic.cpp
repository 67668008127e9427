#include "lic.h"

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "core/error.h"

namespace strata {

namespace {

// Below this scaled speed a direction is not defined (normalising would divide by denormals).
constexpr double kTinySpeed = 1e-20;

// Lower corner and fraction of the trilinear cell holding p along one axis: corner in
// [0, max(D-2, 0)], so p = D-1 uses the last cell with fraction 1.
inline void cell(double p, int d, int& i0, int& i1, double& t) {
    i0 = std::min(static_cast<int>(std::floor(p)), std::max(d - 2, 0));
    i0 = std::max(i0, 0);
    i1 = std::min(i0 + 1, d - 1);
    t = p - i0;
}

template <typename T, typename Get>
T trilinear(const glm::ivec3& dims, const glm::dvec3& p, Get get) {
    int x0, x1, y0, y1, z0, z1;
    double tx, ty, tz;
    cell(p.x, dims.x, x0, x1, tx);
    cell(p.y, dims.y, y0, y1, ty);
    cell(p.z, dims.z, z0, z1, tz);
    const T c00 = get(x0, y0, z0) * (1 - tx) + get(x1, y0, z0) * tx;
    const T c10 = get(x0, y1, z0) * (1 - tx) + get(x1, y1, z0) * tx;
    const T c01 = get(x0, y0, z1) * (1 - tx) + get(x1, y0, z1) * tx;
    const T c11 = get(x0, y1, z1) * (1 - tx) + get(x1, y1, z1) * tx;
    const T c0 = c00 * (1 - ty) + c10 * ty;
    const T c1 = c01 * (1 - ty) + c11 * ty;
    return c0 * (1 - tz) + c1 * tz;
}

// |v| without overflow or underflow in the squares.
double safeLength(const glm::dvec3& v) {
    const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    if (!(m > 0) || !std::isfinite(m))
        return m > 0 ? m : 0.0;
    return m * glm::length(v / m);
}

}  // namespace

int licStepsFor(double length, double maxStep) {
    if (!(length > 0))
        return 0;
    // The tolerance keeps 10 / 0.5 at 20 steps when the quotient rounds up to 20.000000000004;
    // counts past the int range saturate (callers refuse them).
    const double steps = std::ceil(length / maxStep * (1 - 1e-12));
    return steps < INT_MAX ? std::max(1, static_cast<int>(steps)) : INT_MAX;
}

double licKernelWeight(LicKernel kernel, int s, int steps) {
    if (kernel == LicKernel::Box)
        return 1.0;
    return 0.5 * (1.0 + std::cos(std::numbers::pi * s / (steps + 1)));
}

namespace {

void checkVectors(const Volume& vectors, const std::string& who) {
    if (vectors.components != 3) {
        throw Error(who + ": vectors '" + vectors.fieldName + "' has " +
                    std::to_string(vectors.components) + " components, expected 3");
    }
    vectors.validate(who);
}

// Voxel (x, y, z)'s world vector, non-finite ones as zero (no flow).
glm::dvec3 finiteVector(const Volume& vectors, int x, int y, int z) {
    const glm::dvec3 v(vectors.value(x, y, z, 0), vectors.value(x, y, z, 1),
                       vectors.value(x, y, z, 2));
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) ? v : glm::dvec3(0.0);
}

}  // namespace

VectorField::VectorField(const Volume& vectors, const std::string& who,
                         const std::function<TopSpeeds(const TopSpeeds&)>& agree)
    : dims_(vectors.dimensions) {
    checkVectors(vectors, who);
    indexToWorld_ = vectors.indexToWorld();
    worldToIndex_ = glm::inverse(indexToWorld_);
    const glm::dmat3 indexToWorld = glm::dmat3(vectors.indexToWorld());
    const glm::dmat3 worldToIndex = glm::inverse(indexToWorld);
    scaled_.resize(vectors.voxelCount());
    TopSpeeds tops;
    for (int k = 0, i = 0; k < dims_.z; ++k) {
        for (int y = 0; y < dims_.y; ++y) {
            for (int x = 0; x < dims_.x; ++x, ++i) {
                const glm::dvec3 v = finiteVector(vectors, x, y, k);
                glm::dvec3& w = scaled_[static_cast<std::size_t>(i)];
                w = worldToIndex * v;
                tops.world = std::max(tops.world, safeLength(v));
                tops.index = std::max(tops.index, safeLength(w));
            }
        }
    }
    if (agree)
        tops = agree(tops);
    topSpeed_ = tops.world;
    if (tops.index > 0) {
        for (glm::dvec3& w : scaled_)
            w /= tops.index;
        indexPerWorldSpeed_ = tops.index / topSpeed_;
        scaledToWorld_ = indexToWorld * indexPerWorldSpeed_;
    }
}

LicMetricFrame VectorField::metricFrame(LicMetric metric) const {
    if (metric == LicMetric::Index)
        return {};
    const glm::dmat3 a(indexToWorld_);
    const double scale = std::max({glm::length(a[0]), glm::length(a[1]), glm::length(a[2])});
    return {a / scale, scale, scale * indexPerWorldSpeed_};
}

glm::dvec3 VectorField::sampleScaled(const glm::dvec3& p) const {
    const glm::dvec3 q = glm::clamp(p, glm::dvec3(0.0), glm::dvec3(dims_ - 1));
    return trilinear<glm::dvec3>(dims_, q, [this](int x, int y, int z) {
        return scaled_[(static_cast<std::size_t>(z) * dims_.y + y) * dims_.x + x];
    });
}

bool VectorField::contains(const glm::dvec3& p) const {
    const glm::dvec3 lo(-kDomainSlack), hi = glm::dvec3(dims_ - 1) + kDomainSlack;
    return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z;
}

LicNoiseField::LicNoiseField(const Volume& noise, const std::string& who)
    : dims_(noise.dimensions) {
    if (noise.components != 1) {
        throw Error(who + ": noise '" + noise.fieldName + "' has " +
                    std::to_string(noise.components) + " components, expected 1");
    }
    noise.validate(who);
    values_.resize(noise.voxelCount());
    double sum = 0;
    for (int k = 0, i = 0; k < dims_.z; ++k) {
        for (int y = 0; y < dims_.y; ++y) {
            for (int x = 0; x < dims_.x; ++x, ++i) {
                const double v = noise.value(x, y, k);
                values_[static_cast<std::size_t>(i)] = std::isfinite(v) ? v : 0.0;
                sum += values_[static_cast<std::size_t>(i)];
            }
        }
    }
    mean_ = values_.empty() ? 0.0 : sum / static_cast<double>(values_.size());
}

double LicNoiseField::sample(const glm::dvec3& u) const {
    const glm::dvec3 last = glm::dvec3(dims_ - 1);
    const glm::dvec3 q = glm::clamp(u * last, glm::dvec3(0.0), last);
    return trilinear<double>(dims_, q, [this](int x, int y, int z) {
        return values_[(static_cast<std::size_t>(z) * dims_.y + y) * dims_.x + x];
    });
}

namespace {

// The integrand: the scaled index vector, normalised in the metric if asked. False where the
// flow stalls.
bool direction(const VectorField& field, const LicParameters& params, const LicMetricFrame& metric,
               double stallSpeed, const glm::dvec3& p, glm::dvec3& out) {
    if (!field.contains(p))
        return false;
    const glm::dvec3 w = field.sampleScaled(p);
    const double length = glm::length(w);  // |w| <= 1 here, so the squares cannot overflow
    if (!(field.scaledWorldSpeed(w) > stallSpeed) || !(length > kTinySpeed))
        return false;
    // |matrix w| >= |w| times the ratio of the smallest to the largest spacing: not 0 here.
    out = params.normalize ? w / glm::length(metric.matrix * w) : metric.unnormalizedScale * w;
    return true;
}

double stallSpeedOf(const VectorField& field, const LicParameters& params) {
    if (!(field.topSpeed() > 0))
        return std::numeric_limits<double>::infinity();
    return std::max(params.minSpeed / field.topSpeed(), kTinySpeed);
}

}  // namespace

LicTrace licTrace(const VectorField& field, const LicParameters& params, glm::dvec3 p, int sign) {
    LicTrace trace;
    trace.points.reserve(static_cast<std::size_t>(std::max(params.steps, 0)));
    const double stall = stallSpeedOf(field, params);
    const LicMetricFrame metric = field.metricFrame(params.metric);
    const double h = sign * params.stepLength / metric.stepScale;
    const auto integrand = [&](const glm::dvec3& q, glm::dvec3& out) {
        return direction(field, params, metric, stall, q, out);
    };
    for (int n = 0; n < params.steps; ++n) {
        glm::dvec3 k1, k2, k3, k4, next;
        if (!integrand(p, k1)) {
            trace.stop = field.contains(p) ? LicStop::Stall : LicStop::Domain;
            return trace;
        }
        if (params.integrator == LicIntegrator::Euler) {
            next = p + h * k1;
        } else {
            if (!integrand(p + 0.5 * h * k1, k2) || !integrand(p + 0.5 * h * k2, k3) ||
                !integrand(p + h * k3, k4)) {
                trace.stop = field.contains(p + 0.5 * h * k1) && field.contains(p + 0.5 * h * k2) &&
                                     field.contains(p + h * k3)
                                 ? LicStop::Stall
                                 : LicStop::Domain;
                return trace;
            }
            next = p + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        if (!field.contains(next)) {
            trace.stop = LicStop::Domain;
            return trace;
        }
        p = next;
        trace.points.push_back(p);
    }
    trace.stop = LicStop::Length;
    return trace;
}

LicValue licAt(const VectorField& field, const LicNoiseField& noise, const LicParameters& params,
               const glm::dvec3& p) {
    LicValue value;
    if (!field.contains(p))
        return value;
    const glm::dvec3 w = field.sampleScaled(p);
    const double scaledSpeed = field.scaledWorldSpeed(w);
    value.speed = scaledSpeed * field.topSpeed();
    if (!(scaledSpeed > stallSpeedOf(field, params)) || !(glm::length(w) > kTinySpeed)) {
        return value;
    }

    const glm::ivec3 dims = field.dimensions();
    glm::dvec3 toUnit;
    glm::dvec3 offset(0.0);
    for (int a = 0; a < 3; ++a) {
        toUnit[a] = dims[a] > 1 ? 1.0 / (dims[a] - 1) : 0.0;
        offset[a] = dims[a] > 1 ? 0.0 : 0.5;
    }
    const auto noiseAt = [&](const glm::dvec3& q) { return noise.sample(q * toUnit + offset); };

    double weightSum = licKernelWeight(params.kernel, 0, params.steps);
    double squareSum = weightSum * weightSum;
    double sum = weightSum * noiseAt(p);
    for (int sign : {1, -1}) {
        const LicTrace trace = licTrace(field, params, p, sign);
        for (std::size_t i = 0; i < trace.points.size(); ++i) {
            const double weight =
                licKernelWeight(params.kernel, static_cast<int>(i) + 1, params.steps);
            sum += weight * noiseAt(trace.points[i]);
            weightSum += weight;
            squareSum += weight * weight;
        }
    }
    value.intensity = sum / weightSum;
    value.gain = weightSum / std::sqrt(squareSum);
    value.empty = false;
    return value;
}

glm::ivec3 licOutputDimensions(glm::ivec3 vectorDimensions, double scale) {
    glm::ivec3 out;
    for (int a = 0; a < 3; ++a) {
        out[a] = vectorDimensions[a] > 1
                     ? static_cast<int>(std::lround((vectorDimensions[a] - 1) * scale)) + 1
                     : vectorDimensions[a];
        out[a] = std::max(out[a], 1);
    }
    return out;
}

glm::dvec3 licOutputToVectorIndex(glm::ivec3 o, glm::ivec3 outputDimensions,
                                  glm::ivec3 vectorDimensions) {
    glm::dvec3 p;
    for (int a = 0; a < 3; ++a) {
        const double last = vectorDimensions[a] - 1;
        p[a] = outputDimensions[a] > 1 ? o[a] * last / (outputDimensions[a] - 1) : 0.5 * last;
    }
    return p;
}

Volume licOutputFrame(const Volume& vectors, glm::ivec3 outputDimensions) {
    Volume out;
    out.dimensions = outputDimensions;
    out.components = 2;
    out.format = VoxelFormat::Float32;
    out.orientation = vectors.orientation;
    out.fieldName = "lic";
    for (int a = 0; a < 3; ++a) {
        const double last = vectors.dimensions[a] - 1;
        out.spacing[a] = outputDimensions[a] > 1
                             ? vectors.spacing[a] * last / (outputDimensions[a] - 1)
                             : vectors.spacing[a];
    }
    // A single output sample on an axis sits at the middle of the vector box.
    const glm::dvec3 p0 =
        licOutputToVectorIndex(glm::ivec3(0), outputDimensions, vectors.dimensions);
    out.origin = glm::dvec3(vectors.indexToWorld() * glm::dvec4(p0, 1.0));
    return out;
}

std::vector<LicRawVoxel> licRawReference(const Volume& vectors, const Volume& noise,
                                         const LicParameters& params, glm::ivec3 outputDimensions) {
    const VectorField field(vectors, "licVolumeReference");
    const LicNoiseField noiseField(noise, "licVolumeReference");
    std::vector<LicRawVoxel> raw(static_cast<std::size_t>(outputDimensions.x) * outputDimensions.y *
                                 outputDimensions.z);
    std::size_t i = 0;
    for (int z = 0; z < outputDimensions.z; ++z) {
        for (int y = 0; y < outputDimensions.y; ++y) {
            for (int x = 0; x < outputDimensions.x; ++x, ++i) {
                const glm::dvec3 p =
                    licOutputToVectorIndex({x, y, z}, outputDimensions, vectors.dimensions);
                const LicValue v = licAt(field, noiseField, params, p);
                // Speeds past the float range (|v| of float vectors can reach sqrt(3) FLT_MAX)
                // saturate.
                raw[i] = {static_cast<float>(v.intensity),
                          static_cast<float>(std::min(v.speed, static_cast<double>(FLT_MAX))),
                          static_cast<float>(v.gain), v.empty ? 0.0f : 1.0f};
            }
        }
    }
    return raw;
}

LicContrastStatistics licApplyContrast(const std::vector<LicRawVoxel>& raw, double noiseMean,
                                       const LicParameters& params, std::vector<float>& out) {
    LicContrastStatistics stats;
    if (params.contrast == LicContrast::Normalize) {
        // Two passes (mean, then squared deviations): no cancellation for z far from 0.
        double sum = 0;
        for (const LicRawVoxel& r : raw) {
            if (r.filled > 0) {
                sum += licContrastZ(r, noiseMean);
                ++stats.voxels;
            }
        }
        if (stats.voxels > 0) {
            stats.mean = sum / static_cast<double>(stats.voxels);
            double squares = 0;
            for (const LicRawVoxel& r : raw) {
                if (r.filled > 0)
                    squares += (licContrastZ(r, noiseMean) - stats.mean) *
                               (licContrastZ(r, noiseMean) - stats.mean);
            }
            stats.deviation = std::sqrt(squares / static_cast<double>(stats.voxels));
        }
    }
    licApplyContrastWith(raw, noiseMean, params, stats, out);
    return stats;
}

void licApplyContrastWith(const std::vector<LicRawVoxel>& raw, double noiseMean,
                          const LicParameters& params, LicContrastStatistics& stats,
                          std::vector<float>& out) {
    out.resize(raw.size() * 2);
    for (std::size_t i = 0; i < raw.size(); ++i) {
        out[2 * i] = raw[i].intensity;
        out[2 * i + 1] = raw[i].speed;
    }
    if (params.contrast == LicContrast::None || stats.voxels == 0)
        return;
    const double scale = stats.deviation > 0 ? params.contrastDeviation / stats.deviation : 0.0;
    for (std::size_t i = 0; i < raw.size(); ++i) {
        if (!(raw[i].filled > 0))
            continue;
        const double v = 0.5 + (licContrastZ(raw[i], noiseMean) - stats.mean) * scale;
        if (v < 0 || v > 1)
            ++stats.clamped;
        out[2 * i] = static_cast<float>(std::clamp(v, 0.0, 1.0));
    }
}

std::shared_ptr<Volume> licVolumeReference(const Volume& vectors, const Volume& noise,
                                           const LicParameters& params,
                                           glm::ivec3 outputDimensions) {
    const std::vector<LicRawVoxel> raw = licRawReference(vectors, noise, params, outputDimensions);
    auto out = std::make_shared<Volume>(licOutputFrame(vectors, outputDimensions));
    std::vector<float> values;
    licApplyContrast(raw, LicNoiseField(noise, "licVolumeReference").mean(), params, values);
    out->bytes.resize(values.size() * sizeof(float));
    std::memcpy(out->bytes.data(), values.data(), out->bytes.size());
    out->updateStatistics();
    return out;
}

}  // namespace strata
