#pragma once

#include <functional>
#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <vector>

#include "data/volume.h"

// 3D line integral convolution, the double-precision reference for glsl/lic/lic.comp. The GPU
// shader follows this file step for step (same stop rules, same sample positions, same kernel),
// so the two differ by float rounding only.
//
// Spaces:
//   vector index space  p in [0, D-1]^3 for a vector volume of D voxels per axis; streamlines
//                       are integrated here. Step lengths are in its voxels (LicMetric::Index)
//                       or in world units, the data units of the spacing (LicMetric::World):
//                       the integrand is then the index vector whose world image is a unit
//                       vector, so a step of h moves the point h data units whatever the grid.
//   normalised box      u = p / (D-1) in [0, 1]^3 (an axis with D = 1 maps to 0.5); the noise
//                       volume is sampled there, its voxel j at u = j / (N-1), whatever its own
//                       spacing or origin, so noise resolution is independent of the flow grid.
//   output grid         voxel o of O per axis sits at p = o * (D-1) / (O-1): the output covers the
//                       same box as the vectors (O = D gives p = o).

namespace strata {

enum class LicIntegrator { Euler, Rk4 };
enum class LicKernel { Box, Hann };
// What a unit of stepLength is: a vector voxel (index space) or a data unit (world space).
enum class LicMetric { Index, World };
// None: the kernel-weighted mean of the noise (the paper's "mean value"). Normalize: that mean
// made independent of the kernel (licNormalizeContrast below).
enum class LicContrast { None, Normalize };

struct LicParameters {
    LicIntegrator integrator = LicIntegrator::Rk4;
    LicKernel kernel = LicKernel::Box;
    LicMetric metric = LicMetric::Index;
    // Per step, in the metric's units (at the field's top speed if not normalised).
    double stepLength = 0.5;
    int steps = 20;  // steps each way: 2 * steps + 1 samples at most
    // On: unit speed in the metric (every streamline equally long); off: proportional to the
    // speed, the fastest voxel moving stepLength (LicMetricFrame).
    bool normalize = true;
    double minSpeed = 0.0;  // data units; at or below it the output is empty and traces stop
    LicContrast contrast = LicContrast::None;
    double contrastDeviation = 0.15;  // Normalize: the output's standard deviation about 0.5
};

// Steps each way for a streamline of `length` (each way) in steps of at most `maxStep`:
// ceil(length / maxStep), 0 for length 0. The step actually taken is length / steps, so the
// streamline is exactly `length` long (a step that would overshoot is never taken).
int licStepsFor(double length, double maxStep);

// Kernel weight of sample s in [-steps, steps]: box 1; Hann 0.5 (1 + cos(pi s / (steps + 1))),
// which is positive at both ends and vanishes just beyond them.
double licKernelWeight(LicKernel kernel, int s, int steps);

// What one unit of step is in vector index space, for a metric. An index displacement d moves
// |A d| data units, A = orientation * diag(spacing). Index: matrix I, stepScale 1,
// unnormalizedScale 1 (the integrand is w or w / |w|). World: matrix A / a with a the largest
// column length of A (near unit whatever the spacing's magnitude, so floats hold it), stepScale
// a: a step of h data units is h / a in these units, and the integrand w / |matrix w| moves
// exactly h; not normalised the integrand is unnormalizedScale * w, which moves the fastest
// voxel h.
struct LicMetricFrame {
    glm::dmat3 matrix{1.0};
    double stepScale = 1;
    double unnormalizedScale = 1;
};

// A vector volume as a double-precision trilinear field in its index space (LIC integrates
// there; stream lines use it through worldToIndex()). Vectors are world
// vectors; integration needs them in index space, v_index = M^-1 v_world with
// M = orientation * diag(spacing), so streamlines follow the flow in anisotropic or rotated
// grids too. Non-finite vectors (NaN or Inf in any component) are stored as zero: no flow, so
// traces stop there. Index vectors are divided by their largest magnitude on load (|w| <= 1),
// which keeps squared magnitudes finite for huge inputs (1e30 and up) and is exactly what the
// GPU is given.
class VectorField {
public:
    // The largest finite |v_world| and |v_index| of a vector volume (what the field scales by).
    struct TopSpeeds {
        double world = 0, index = 0;
    };
    // Throws Error "<who>: vectors '<field>' has N components, expected 3" and the like. With
    // `agree`, the field is scaled by what it returns for the field's own top speeds instead: a
    // data-parallel rank's piece of a field scaled as the whole field is (the maxima over every
    // rank's piece). One pass over the voxels either way.
    explicit VectorField(const Volume& vectors, const std::string& who = "VectorField",
                         const std::function<TopSpeeds(const TopSpeeds&)>& agree = {});

    glm::ivec3 dimensions() const { return dims_; }
    // Largest finite |v_world| (data units); 0 for a field without flow.
    double topSpeed() const { return topSpeed_; }
    // Scaled index vectors w, one per voxel (x fastest): the GPU's upload.
    const std::vector<glm::dvec3>& scaledVectors() const { return scaled_; }
    // Maps w to v_world / topSpeed (entries of the order of the spacing ratios).
    const glm::dmat3& scaledToWorld() const { return scaledToWorld_; }

    // Trilinear interpolation of w at p (clamped into the grid).
    glm::dvec3 sampleScaled(const glm::dvec3& p) const;
    // |v_world| / topSpeed for a scaled index vector w.
    double scaledWorldSpeed(const glm::dvec3& w) const { return glm::length(scaledToWorld_ * w); }
    // Inside the grid's box [0, D-1]^3, widened by kDomainSlack: a position that lands on the
    // border up to rounding (a diagonal step of sqrt(2) along a normalised (1, 1, 0)) counts
    // as on it, and float (GPU) and double (here) agree about it.
    bool contains(const glm::dvec3& p) const;
    static constexpr double kDomainSlack = 1e-4;  // voxels
    // The world vector (data units) at index position p; p must be inside.
    glm::dvec3 sampleWorld(const glm::dvec3& p) const {
        return scaledToWorld_ * sampleScaled(p) * topSpeed_;
    }
    glm::dvec3 worldToIndex(const glm::dvec3& world) const {
        return glm::dvec3(worldToIndex_ * glm::dvec4(world, 1.0));
    }
    glm::dvec3 indexToWorld(const glm::dvec3& p) const {
        return glm::dvec3(indexToWorld_ * glm::dvec4(p, 1.0));
    }
    // How the metric measures an index-space displacement d: |matrix d| / ... (LicMetricFrame).
    LicMetricFrame metricFrame(LicMetric metric) const;

private:
    glm::ivec3 dims_;
    glm::dmat4 indexToWorld_{1.0};
    glm::dmat4 worldToIndex_{1.0};
    double topSpeed_ = 0;
    double indexPerWorldSpeed_ = 1;  // top |v_index| / top |v_world|
    glm::dmat3 scaledToWorld_{1.0};
    std::vector<glm::dvec3> scaled_;
};

// A scalar volume sampled trilinearly in the normalised box [0, 1]^3 (clamped).
class LicNoiseField {
public:
    explicit LicNoiseField(const Volume& noise, const std::string& who = "LicNoiseField");
    double sample(const glm::dvec3& u) const;
    // Mean over the voxels (non-finite ones as 0, like everywhere else): the centre the
    // contrast normalisation scales about.
    double mean() const { return mean_; }

private:
    glm::ivec3 dims_;
    std::vector<double> values_;
    double mean_ = 0;
};

// Where a trace stopped.
enum class LicStop { Length, Domain, Stall };

struct LicTrace {
    std::vector<glm::dvec3> points;  // after the start point, in order
    LicStop stop = LicStop::Length;
};

// The points a LIC streamline visits from `start` (vector index space), `direction` +1 forward
// or -1 backward, at most params.steps of them. A step is not taken (and the trace stops) when
// any of its stages falls outside the domain or stalls: world speed at or below
// max(minSpeed, 1e-20 topSpeed), or |w| at or below 1e-20 (keeps normalisation away from
// denormals).
LicTrace licTrace(const VectorField& field, const LicParameters& params, glm::dvec3 start,
                  int direction);

struct LicValue {
    double intensity = 0;  // kernel-weighted mean of the noise along the streamline
    double speed = 0;      // |v| at the start, in data units
    // sum(w_s) / sqrt(sum(w_s^2)): for independent noise samples of deviation sigma the mean
    // has deviation sigma / gain, so (intensity - noise mean) * gain no longer depends on the
    // kernel's length nor on where the traces stopped. 0 where empty.
    double gain = 0;
    bool empty = true;  // the speed at or below minSpeed (or no flow): intensity 0
};

// LIC at one point in vector index space: empty ({0, speed}) where the speed is at or below
// minSpeed, else sum(w_s n(p_s)) / sum(w_s) over the samples the traces reached.
LicValue licAt(const VectorField& field, const LicNoiseField& noise, const LicParameters& params,
               const glm::dvec3& p);

// Output grid size for a scale factor: round((D - 1) * scale) + 1 per axis (D where D = 1).
glm::ivec3 licOutputDimensions(glm::ivec3 vectorDimensions, double scale);
// Vector index position of output voxel o.
glm::dvec3 licOutputToVectorIndex(glm::ivec3 o, glm::ivec3 outputDimensions,
                                  glm::ivec3 vectorDimensions);

// What the GPU shader writes per output voxel, before the contrast step: (intensity, speed,
// gain, 1 if not empty else 0), all float32. The reference makes the same array, so the contrast
// step below runs on both alike.
struct LicRawVoxel {
    float intensity, speed, gain, filled;
};

struct LicContrastStatistics {
    std::size_t voxels = 0;   // non-empty voxels the statistics are over
    double mean = 0;          // of (intensity - noiseMean) * gain over them
    double deviation = 0;     // standard deviation of the same
    std::size_t clamped = 0;  // normalised values clamped to 0 or 1
};

// The contrast step. LicContrast::None: the intensities as they are. Normalize: the paper only
// takes the mean (Section 4); the mean of n independent samples has 1/sqrt(n) of their
// contrast, so longer kernels fade into grey. Each non-empty voxel's z = (intensity -
// noiseMean) * gain (unit deviation for independent samples, whatever the kernel and wherever
// the traces stopped), then over all non-empty voxels z is standardised to mean 0.5 and
// standard deviation contrastDeviation, clamped to [0, 1] (a constant z gives 0.5). Empty voxels
// stay 0. Returns the statistics (computed in double).
LicContrastStatistics licApplyContrast(const std::vector<LicRawVoxel>& raw, double noiseMean,
                                       const LicParameters& params, std::vector<float>& out);
// What Normalize standardises, for a filled voxel: (intensity - noiseMean) * gain.
inline double licContrastZ(const LicRawVoxel& r, double noiseMean) {
    return (r.intensity - noiseMean) * r.gain;
}
// The contrast step with given statistics (stats.mean and stats.deviation of z: a data-parallel
// run's, summed over every rank's piece); counts the clamped values into stats.clamped.
void licApplyContrastWith(const std::vector<LicRawVoxel>& raw, double noiseMean,
                          const LicParameters& params, LicContrastStatistics& stats,
                          std::vector<float>& out);

// The raw per-voxel values on the CPU (the GPU shader's output, in double then rounded).
std::vector<LicRawVoxel> licRawReference(const Volume& vectors, const Volume& noise,
                                         const LicParameters& params, glm::ivec3 outputDimensions);

// The whole LIC volume on the CPU: two float32 components (intensity, speed) per voxel, in the
// vector volume's world box (same origin and orientation; spacing scaled to the output grid),
// after the contrast step.
std::shared_ptr<Volume> licVolumeReference(const Volume& vectors, const Volume& noise,
                                           const LicParameters& params,
                                           glm::ivec3 outputDimensions);

// The frame a LIC output of `outputDimensions` has over `vectors`: dimensions, spacing, origin,
// orientation, two float32 components, no data yet.
Volume licOutputFrame(const Volume& vectors, glm::ivec3 outputDimensions);

}  // namespace strata
