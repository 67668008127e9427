#include "lic_volume.h"

#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstring>

#include "algorithm/lic.h"
#include "core/strings.h"
#include "gl/context.h"
#include "gl/state.h"
#include "glsl/lic/lic_constants.h"
#include "glsl/util/bindings.h"

namespace strata {

const ProcessorInfo& LicVolume::processorInfo() {
    static const ProcessorInfo info{
        "LicVolume", "LIC Volume", "Flow",
        "3D line integral convolution of a noise volume along a vector volume (GLSL compute): "
        "Euler or RK4, box or Hann kernel, streamline length and step in data units (or in "
        "vector voxels), contrast normalised so long kernels keep their streaks. Outputs (LIC "
        "intensity, speed) per voxel over the vector volume's box; intensity 0 where the flow "
        "is at or below minSpeed."};
    return info;
}

LicVolume::LicVolume(std::string identifier)
    : Processor(std::move(identifier)),
      integrator_("integrator", "Integrator",
                  {{LicIntegrator::Euler, "euler"}, {LicIntegrator::Rk4, "rk4"}},
                  LicIntegrator::Rk4,
                  "euler: first order, one vector lookup per step; rk4: fourth order, four",
                  InvalidationLevel::Resources),
      units_("units", "Units", {{LicMetric::World, "world"}, {LicMetric::Index, "voxels"}},
             LicMetric::World,
             "world: length and step in data units (the vector volume's spacing), independent "
             "of the grid; voxels: steps and stepLength in vector voxels (workspaces saved "
             "before this property load so)"),
      length_("length", "Streamline length", 10.0, 0.0, 1e30,
              "units world: streamline length each way in data units (the streak is twice "
              "as long)"),
      step_("step", "Step", 0.5, 1e-9, 1e30,
            "units world: largest step in data units; the step taken is length / ceil(length "
            "/ step) (with normalize off: at the field's top speed)"),
      stepLength_("stepLength", "Step length", 0.5, 0.01, 16.0,
                  "units voxels: step in voxels of the vector volume (with normalize off: the "
                  "step at the field's top speed)"),
      steps_("steps", "Steps each way", 20, 0, 1000,
             "units voxels: steps forward and as many backward (2 steps + 1 samples)"),
      kernel_("kernel", "Kernel", {{LicKernel::Box, "box"}, {LicKernel::Hann, "hann"}},
              LicKernel::Box,
              "Convolution weights along the streamline: box (equal) or hann "
              "(0.5 (1 + cos(pi s / (steps + 1))), smoother streaks)",
              InvalidationLevel::Resources),
      normalize_("normalize", "Normalize vectors", true,
                 "On: every streamline has the same length (in data units or voxels, as units "
                 "says); off: length grows with speed (slow flow gives short streaks)",
                 InvalidationLevel::Resources),
      contrast_("contrast", "Contrast",
                {{LicContrast::Normalize, "normalize"}, {LicContrast::None, "none"}},
                LicContrast::Normalize,
                "normalize: (mean - noise mean) x sum(w) / sqrt(sum(w^2)) per voxel, then over "
                "the non-empty voxels mean 0.5 and standard deviation contrastDeviation, "
                "clamped to [0, 1]: longer kernels do not fade into grey; none: the "
                "kernel-weighted mean of the noise (the paper)"),
      contrastDeviation_("contrastDeviation", "Contrast deviation", 0.15, 0.001, 1.0,
                         "contrast normalize: standard deviation of the output intensity over "
                         "the non-empty voxels (about 0.5)"),
      minSpeed_("minSpeed", "Min speed", 0.0, 0.0, 1e30,
                "Speed (data units) at or below which the output is empty (intensity 0) and "
                "streamlines stop"),
      scale_("scale", "Resolution scale", 1.0, 0.25, 8.0,
             "Output voxels per vector voxel along each axis (the output covers the same box)"),
      vectors_("vectors", "A 3-component vector volume (world vectors)"),
      noise_("noise", "A scalar noise volume, sampled in the vector volume's normalised box"),
      volume_("volume", "(LIC intensity, speed) per voxel, float32, over the vector volume's box") {
    addProperty(integrator_);
    addProperty(units_);
    addProperty(length_);
    addProperty(step_);
    addProperty(stepLength_);
    addProperty(steps_);
    addProperty(kernel_);
    addProperty(normalize_);
    addProperty(contrast_);
    addProperty(contrastDeviation_);
    addProperty(minSpeed_);
    addProperty(scale_);
    addPort(vectors_);
    addPort(noise_);
    addPort(volume_);
}

LicVolume::~LicVolume() = default;

void LicVolume::loaded(const Json& savedProperties) {
    // Before units existed, stepLength and steps were vector voxels and the output the plain
    // mean. A file written since names units whenever it sets them (voxels is not the
    // default, and world refuses them), so this finds exactly the old files.
    if (!savedProperties.contains("units") &&
        (savedProperties.contains("stepLength") || savedProperties.contains("steps"))) {
        units_.setValue(LicMetric::Index);
        if (!savedProperties.contains("contrast"))
            contrast_.setValue(LicContrast::None);
    }
}

void LicVolume::initializeResources() {
    gl::Context::shared().makeCurrent();
    const std::vector<gl::ShaderDefine> defines = {
        {"STRATA_LIC_INTEGRATOR",
         integrator_.value() == LicIntegrator::Rk4 ? "STRATA_LIC_RK4" : "STRATA_LIC_EULER"},
        {"STRATA_LIC_KERNEL",
         kernel_.value() == LicKernel::Hann ? "STRATA_LIC_HANN" : "STRATA_LIC_BOX"},
        {"STRATA_LIC_NORMALIZE", normalize_.get() ? "1" : "0"}};
    program_ = gl::Program::compute("lic/lic.comp", defines);
}

namespace {

std::string dimensionsText(glm::ivec3 d) {
    return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z);
}

// The properties of the unit system not in use that differ from their defaults.
std::string changedOnes(std::initializer_list<const Property*> properties) {
    std::string names;
    for (const Property* p : properties) {
        if (!p->isDefault())
            names += (names.empty() ? "" : ", ") + p->identifier() + " " + jsonText(p->toJson());
    }
    return names;
}

// Textures larger than the GPU's largest 3D texture are refused, naming which.
void checkTextureSizes(glm::ivec3 vectorDims, glm::ivec3 noiseDims, glm::ivec3 outDims) {
    const int maxSize = gl::max3DTextureSize();
    for (const auto& [what, dims] : {std::pair{"vectors", vectorDims},
                                     std::pair{"noise", noiseDims}, std::pair{"output", outDims}}) {
        if (dims.x > maxSize || dims.y > maxSize || dims.z > maxSize) {
            throw Error(std::string("LicVolume: ") + what + " volume " + dimensionsText(dims) +
                        " exceeds GL_MAX_3D_TEXTURE_SIZE " + std::to_string(maxSize));
        }
    }
}

// The field's scaled vectors as RGBA, not RGB: 16-byte texels fetch faster (30 % on
// llvmpipe) and every GPU has them.
gl::Texture3D vectorTexture(const VectorField& field) {
    const glm::ivec3 dims = field.dimensions();
    std::vector<float> scaled(field.scaledVectors().size() * 4, 0.0f);
    for (std::size_t i = 0; i < field.scaledVectors().size(); ++i) {
        for (int c = 0; c < 3; ++c)
            scaled[i * 4 + c] = static_cast<float>(field.scaledVectors()[i][c]);
    }
    gl::Texture3D texture(dims.x, dims.y, dims.z, GL_RGBA32F);
    texture.upload(GL_RGBA, GL_FLOAT, scaled);
    return texture;
}

// The noise, non-finite values as 0; `mean` receives the same mean as LicNoiseField::mean().
gl::Texture3D noiseTexture(const Volume& noise, double& mean) {
    const glm::ivec3 dims = noise.dimensions;
    std::vector<float> values(noise.voxelCount());
    double sum = 0;
    for (int z = 0, i = 0; z < dims.z; ++z) {
        for (int y = 0; y < dims.y; ++y) {
            for (int x = 0; x < dims.x; ++x, ++i) {
                const double v = noise.value(x, y, z);
                values[static_cast<std::size_t>(i)] =
                    std::isfinite(v) ? static_cast<float>(v) : 0.0f;
                sum += std::isfinite(v) ? v : 0.0;
            }
        }
    }
    mean = values.empty() ? 0.0 : sum / static_cast<double>(values.size());
    gl::Texture3D texture(dims.x, dims.y, dims.z, GL_R32F);
    texture.upload(GL_RED, GL_FLOAT, values);
    return texture;
}

// The shader's uniforms: the same mappings as the reference (lic.h), output -> vector index ->
// normalised box, and the integration's steps in the metric's frame. The mappings are the
// whole grids' (wholeVectorDims, wholeOutDims); a piece's textures start at vectorBase and its
// output at outputBase of them (zero for whole volumes).
void setLicUniforms(const gl::Program& program, const VectorField& field,
                    const LicParameters& params, glm::ivec3 noiseDims, glm::ivec3 outDims,
                    glm::ivec3 wholeVectorDims, glm::ivec3 wholeOutDims, glm::ivec3 outputBase,
                    glm::ivec3 vectorBase) {
    const glm::ivec3 vectorDims = field.dimensions();
    glm::vec3 outputToVector, outputOffset, vectorToUnit, unitOffset;
    for (int a = 0; a < 3; ++a) {
        const double last = wholeVectorDims[a] - 1;
        const int outs = wholeOutDims[a];
        outputToVector[a] = outs > 1 ? static_cast<float>(last / (outs - 1)) : 0.0f;
        outputOffset[a] = outs > 1 ? 0.0f : static_cast<float>(0.5 * last);
        vectorToUnit[a] = wholeVectorDims[a] > 1 ? static_cast<float>(1.0 / last) : 0.0f;
        unitOffset[a] = wholeVectorDims[a] > 1 ? 0.0f : 0.5f;
    }
    const double topSpeed = field.topSpeed();
    const double stall =
        topSpeed > 0 ? std::max(params.minSpeed / topSpeed, 1e-20) : static_cast<double>(FLT_MAX);
    program.use();
    program.set("vectorDims", vectorDims);
    program.set("noiseDims", noiseDims);
    program.set("outputDims", outDims);
    program.set("outputBase", glm::vec3(outputBase));
    program.set("vectorBase", glm::vec3(vectorBase));
    program.set("outputToVector", outputToVector);
    program.set("outputOffset", outputOffset);
    program.set("vectorToUnit", vectorToUnit);
    program.set("unitOffset", unitOffset);
    const LicMetricFrame metric = field.metricFrame(params.metric);
    program.set("stepLength", static_cast<float>(params.stepLength / metric.stepScale));
    program.set("steps", params.steps);
    program.set("scaledToWorld", glm::mat3(field.scaledToWorld()));
    program.set("metric", glm::mat3(metric.matrix));
    program.set("unnormalizedScale", static_cast<float>(metric.unnormalizedScale));
    program.set("stallSpeed", static_cast<float>(std::min(stall, static_cast<double>(FLT_MAX))));
    program.set("topSpeed", static_cast<float>(std::min(topSpeed, static_cast<double>(FLT_MAX))));
}

// Normalize's statistics over the whole output on a data-parallel rank: the sums over the
// filled voxels inside its brick (every voxel of the whole grid is in exactly one brick), added
// up over the ranks, in the same two passes as licApplyContrast.
LicContrastStatistics distributedContrast(const std::vector<LicRawVoxel>& raw, const Volume& out,
                                          double noiseMean, PieceAgreement& agreement) {
    const Bounds& brick = agreement.brick();
    const glm::dmat4 toWorld = out.indexToWorld();
    std::vector<char> mine(raw.size(), 0);
    const glm::ivec3 d = out.dimensions;
    for (int z = 0, i = 0; z < d.z; ++z) {
        for (int y = 0; y < d.y; ++y) {
            for (int x = 0; x < d.x; ++x, ++i) {
                const glm::dvec3 p(toWorld * glm::dvec4(x, y, z, 1.0));
                mine[std::size_t(i)] = raw[std::size_t(i)].filled > 0 &&
                                       glm::all(glm::greaterThanEqual(p, brick.min)) &&
                                       glm::all(glm::lessThan(p, brick.max));
            }
        }
    }
    std::vector<double> first{0.0, 0.0};
    for (std::size_t i = 0; i < raw.size(); ++i) {
        if (mine[i]) {
            first[0] += 1.0;
            first[1] += licContrastZ(raw[i], noiseMean);
        }
    }
    agreement.sums(first);
    LicContrastStatistics stats;
    stats.voxels = std::size_t(first[0]);
    if (stats.voxels == 0)
        return stats;
    stats.mean = first[1] / first[0];
    std::vector<double> second{0.0};
    for (std::size_t i = 0; i < raw.size(); ++i) {
        if (mine[i]) {
            const double dz = licContrastZ(raw[i], noiseMean) - stats.mean;
            second[0] += dz * dz;
        }
    }
    agreement.sums(second);
    stats.deviation = std::sqrt(second[0] / first[0]);
    return stats;
}

}  // namespace

LicParameters LicVolume::parameters() const {
    LicParameters params;
    params.metric = units_.value();
    params.normalize = normalize_.get();
    params.minSpeed = minSpeed_.get();
    params.contrast = contrast_.value();
    params.contrastDeviation = contrastDeviation_.get();
    if (params.metric == LicMetric::World) {
        if (const std::string names = changedOnes({&stepLength_, &steps_}); !names.empty()) {
            throw Error("LicVolume: " + names +
                        " apply to units 'voxels'; with units 'world' set length and step "
                        "(data units)");
        }
        params.steps = licStepsFor(length_.get(), step_.get());
        if (params.steps > steps_.maxValue()) {
            throw Error("LicVolume: length " + jsonText(Json(length_.get())) +
                        " in steps of at most " + jsonText(Json(step_.get())) + " needs " +
                        std::to_string(params.steps) + " steps each way, more than " +
                        std::to_string(steps_.maxValue()) + "; use a longer step");
        }
        params.stepLength = params.steps > 0 ? length_.get() / params.steps : step_.get();
    } else {
        if (const std::string names = changedOnes({&length_, &step_}); !names.empty()) {
            throw Error("LicVolume: " + names +
                        " apply to units 'world'; with units 'voxels' set steps and stepLength "
                        "(vector voxels)");
        }
        params.steps = steps_.get();
        params.stepLength = stepLength_.get();
    }
    return params;
}

double LicVolume::inputReach(double voxel) const {
    // The streamline's length each way, and two voxels for the last step's cell and its
    // rounding. With units voxels the length is in vector voxels, whose size the run does not
    // know before reading (`voxel` is the finest grid's): then the whole field, so that the
    // result stays one process's.
    const LicParameters params = parameters();
    if (params.metric != LicMetric::World)
        return 1e30;  // as far as the bricks' open faces: every region holds the whole grid
    return params.steps * params.stepLength + 2.0 * voxel;
}

void LicVolume::setRegion(const std::optional<Bounds>& region) {
    if (region == region_)
        return;
    region_ = region;
    invalidate(InvalidationLevel::Output);
}

void LicVolume::process() {
    gl::Context::shared().makeCurrent();
    const auto start = std::chrono::steady_clock::now();
    const auto vectorVolume = vectors_.getData();
    const auto noiseVolume = noise_.getData();
    // A data-parallel rank: the field scaled by the whole field's top speeds (the ranks'
    // maxima) and the output voxels of the whole output grid that its region needs. Every rank
    // with a region makes the same agreement calls, also one whose piece is the whole grid.
    const bool distributed = region_ && agreement_;
    std::function<VectorField::TopSpeeds(const VectorField::TopSpeeds&)> agree;
    if (distributed) {
        agree = [&](const VectorField::TopSpeeds& tops) {
            std::vector<double> m{tops.world, tops.index};
            agreement_->maxima(m);
            return VectorField::TopSpeeds{m[0], m[1]};
        };
    }
    // The reference's field does the checks, the NaN handling and the scaling; the GPU gets
    // exactly its scaled vectors.
    const VectorField field(*vectorVolume, "LicVolume", agree);
    if (noiseVolume->components != 1) {
        throw Error("LicVolume: noise '" + noiseVolume->fieldName + "' has " +
                    std::to_string(noiseVolume->components) + " components, expected 1");
    }
    noiseVolume->validate("LicVolume");
    const LicParameters params = parameters();
    // The whole vector grid this volume is (a piece of), and the whole output grid.
    Volume wholeVectors;
    wholeVectors.dimensions = vectorVolume->dimensions;
    wholeVectors.spacing = vectorVolume->spacing;
    wholeVectors.orientation = vectorVolume->orientation;
    wholeVectors.origin = vectorVolume->origin;
    glm::ivec3 vectorBase(0);
    if (vectorVolume->piece) {
        wholeVectors.dimensions = vectorVolume->piece->wholeDimensions;
        wholeVectors.origin = vectorVolume->piece->wholeOrigin;
        vectorBase = vectorVolume->piece->offset;
    }
    const glm::ivec3 wholeOut = licOutputDimensions(wholeVectors.dimensions, scale_.get());
    const Volume outFrame = licOutputFrame(wholeVectors, wholeOut);
    VoxelBox outBox{glm::ivec3(0), wholeOut - 1};
    if (distributed) {
        outBox = outFrame.voxelsCovering(*region_, 1);
        // Only output voxels whose vector position lies in the piece.
        for (int a = 0; a < 3; ++a) {
            if (wholeOut[a] > 1 && wholeVectors.dimensions[a] > 1) {
                const double perVector =
                    double(wholeOut[a] - 1) / double(wholeVectors.dimensions[a] - 1);
                const int lo = int(std::ceil(vectorBase[a] * perVector - 1e-9));
                const int hi = int(std::floor(
                    (vectorBase[a] + vectorVolume->dimensions[a] - 1) * perVector + 1e-9));
                outBox.lo[a] = std::max(outBox.lo[a], lo);
                outBox.hi[a] = std::min(outBox.hi[a], hi);
            }
            // At least one voxel where the region misses the grid.
            outBox.lo[a] = std::clamp(outBox.lo[a], 0, wholeOut[a] - 1);
            outBox.hi[a] = std::clamp(outBox.hi[a], outBox.lo[a], wholeOut[a] - 1);
        }
    }
    const glm::ivec3 outDims = outBox.size();
    checkTextureSizes(field.dimensions(), noiseVolume->dimensions, outDims);

    const gl::Texture3D vectors = vectorTexture(field);
    double noiseMean = 0.0;
    const gl::Texture3D noise = noiseTexture(*noiseVolume, noiseMean);
    gl::Texture3D outTexture(outDims.x, outDims.y, outDims.z, GL_RGBA32F);
    vectors.bindTexture(STRATA_TEXTURE_LIC_VECTORS);
    noise.bindTexture(STRATA_TEXTURE_LIC_NOISE);
    outTexture.bindImage(STRATA_IMAGE_LIC_OUTPUT, GL_WRITE_ONLY);
    setLicUniforms(program_, field, params, noiseVolume->dimensions, outDims,
                   wholeVectors.dimensions, wholeOut, outBox.lo, vectorBase);
    // The result is read back right away, so waiting here costs nothing; it also makes the
    // timer meaningful on llvmpipe, which otherwise runs the dispatch after the query ends.
    const auto dispatchStart = std::chrono::steady_clock::now();
    timer_.begin();
    program_.dispatchCovering(glm::uvec3(outDims));
    gl::memoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    gl::finish();
    timer_.end();
    const double dispatchMilliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - dispatchStart)
            .count();

    auto out = std::make_shared<Volume>(distributed ? outFrame.pieceGrid(outBox)
                                                    : licOutputFrame(*vectorVolume, outDims));
    const auto downloaded = outTexture.download<float>(GL_RGBA, GL_FLOAT);
    static_assert(sizeof(LicRawVoxel) == 4 * sizeof(float));
    std::vector<LicRawVoxel> raw(out->voxelCount());
    std::memcpy(raw.data(), downloaded.data(), raw.size() * sizeof(LicRawVoxel));
    std::vector<float> values;
    LicContrastStatistics contrast;
    if (!distributed) {
        contrast = licApplyContrast(raw, noiseMean, params, values);
    } else {
        if (params.contrast == LicContrast::Normalize)
            contrast = distributedContrast(raw, *out, noiseMean, *agreement_);
        licApplyContrastWith(raw, noiseMean, params, contrast, values);
    }
    out->bytes.resize(values.size() * sizeof(float));
    std::memcpy(out->bytes.data(), values.data(), out->bytes.size());
    out->updateStatistics();

    statistics_ = Json::object();
    statistics_["dimensions"] = {outDims.x, outDims.y, outDims.z};
    statistics_["gpuMilliseconds"] = timer_.milliseconds();
    statistics_["dispatchMilliseconds"] = dispatchMilliseconds;  // wall clock, dispatch to finish
    statistics_["milliseconds"] =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    statistics_["topSpeed"] = field.topSpeed();
    statistics_["stepsEachWay"] = params.steps;
    statistics_["step"] = params.stepLength;  // in the units' measure
    statistics_["samplesPerVoxelMax"] = 2 * params.steps + 1;
    if (params.contrast == LicContrast::Normalize) {
        statistics_["contrast"] = {{"voxels", contrast.voxels},
                                   {"mean", contrast.mean},
                                   {"deviation", contrast.deviation},
                                   {"clamped", contrast.clamped}};
    }
    volume_.setData(std::move(out));
}

}  // namespace strata
