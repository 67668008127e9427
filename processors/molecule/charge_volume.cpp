#include "charge_volume.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "algorithm/electrostatics.h"
#include "core/strings.h"
#include "gl/context.h"
#include "gl/objects.h"
#include "gl/state.h"
#include "glsl/util/bindings.h"

namespace strata {
namespace {

// glsl/molecule/potential.comp's PotentialAtom.
struct GpuAtom {
    glm::vec4 positionCharge;  // Å relative to the grid origin, e
    glm::vec4 radius;          // clamp radius, 0, 0, 0
};
static_assert(sizeof(GpuAtom) == 32);

struct CellLists {
    glm::ivec3 dimensions{1};
    glm::dvec3 origin{0.0};  // relative to the grid origin
    double size = 1.0;
    std::vector<GpuAtom> atoms;      // sorted by cell
    std::vector<glm::uvec2> ranges;  // per cell: first, count
};

// Atoms binned into cubes (counting sort); every atom within the cutoff of a point lies in a
// cell at most ceil(cutoff / cellSize) cells away from the point's.
CellLists binAtoms(const std::vector<PointCharge>& charges, const glm::dvec3& gridOrigin,
                   double cellSize) {
    CellLists cells;
    Bounds box;
    for (const auto& c : charges)
        box.extend(c.position - gridOrigin);
    cells.size = cellSize;
    cells.origin = box.empty() ? glm::dvec3(0.0) : box.min;
    if (!box.empty()) {
        cells.dimensions = glm::ivec3(glm::floor(box.size() / cellSize)) + glm::ivec3(1);
    }
    const auto cellIndex = [&](const glm::dvec3& p) {
        const glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor((p - cells.origin) / cellSize)),
                                        glm::ivec3(0), cells.dimensions - 1);
        return std::size_t(c.x) + std::size_t(cells.dimensions.x) *
                                      (std::size_t(c.y) + std::size_t(cells.dimensions.y) * c.z);
    };
    const std::size_t cellCount =
        std::size_t(cells.dimensions.x) * cells.dimensions.y * cells.dimensions.z;
    cells.ranges.assign(cellCount, glm::uvec2(0));
    std::vector<std::size_t> cellOf(charges.size());
    for (std::size_t i = 0; i < charges.size(); ++i) {
        cellOf[i] = cellIndex(charges[i].position - gridOrigin);
        ++cells.ranges[cellOf[i]].y;
    }
    unsigned first = 0;
    for (auto& r : cells.ranges) {
        r.x = first;
        first += r.y;
    }
    std::vector<unsigned> fill(cellCount, 0);
    cells.atoms.resize(charges.size());
    for (std::size_t i = 0; i < charges.size(); ++i) {
        const glm::uvec2 r = cells.ranges[cellOf[i]];
        cells.atoms[r.x + fill[cellOf[i]]++] = {
            glm::vec4(glm::vec3(charges[i].position - gridOrigin), float(charges[i].charge)),
            glm::vec4(float(charges[i].radius), 0.0f, 0.0f, 0.0f)};
    }
    return cells;
}

}  // namespace

const ProcessorInfo& ChargeVolume::processorInfo() {
    static const ProcessorInfo info{
        "ChargeVolume", "Charge Volume", "Molecule",
        "The signed electrostatic potential of the atom charges (PQR) on a grid around the "
        "molecule: Coulomb in a uniform dielectric, Debye-Hückel screened at an ionic strength "
        "(0.15 M by default), clamped at the atom radii (finite everywhere), optional smooth "
        "cutoff; in kT/e or V, computed on the GPU (or by the double-precision CPU reference). "
        "A linearised, continuum model: it neglects the low dielectric of the protein's "
        "interior and its boundary with the solvent, the ions' size (no ion-exclusion or Stern "
        "layer), non-linear (Poisson-Boltzmann) response near highly charged groups, and ion "
        "correlations; APBS solves the first three."};
    return info;
}

ChargeVolume::ChargeVolume(std::string identifier)
    : Processor(std::move(identifier)),
      spacing_("spacing", "Grid spacing", 1.0, 0.05, 10.0, "Å between samples"),
      padding_("padding", "Padding", 5.0, 0.0, 100.0,
               "Å of grid beyond the atoms' bounding box on every side"),
      dielectric_("dielectric", "Dielectric constant", 78.54, 1.0, 1000.0,
                  "Relative permittivity of the uniform medium (78.54: water at 25 °C; 1: vacuum)"),
      ionicStrength_("ionicStrength", "Ionic strength", 0.15, 0.0, 10.0,
                     "mol/L of a 1:1 salt; sets the Debye length sqrt(eps eps0 kT / (2 NA e^2 I)) "
                     "of the screening exp(-r / length) with the dielectric above at 298.15 K "
                     "(0.15 M, physiological: 7.86 Å in water); 0 turns screening off"),
      debyeLength_("debyeLength", "Debye length", 0.0, 0.0, 1000.0,
                   "Å; when above 0, the screening length used instead of the ionic strength's"),
      cutoff_("cutoff", "Cutoff", 0.0, 0.0, 1000.0,
              "Å; charges farther away do not contribute (smooth switch from 0.9 x cutoff); 0 "
              "sums every charge"),
      minimumRadius_("minimumRadius", "Minimum radius", 0.5, 0.01, 10.0,
                     "Å; distances are clamped to each atom's PQR radius, and at least to this"),
      unit_("unit", "Unit", {{PotentialUnit::KtPerE, "kT/e"}, {PotentialUnit::Volt, "V"}},
            PotentialUnit::KtPerE, "kT/e at 298.15 K (as APBS) or volts"),
      device_("device", "Device", {{Device::Gpu, "gpu"}, {Device::Cpu, "cpu"}}, Device::Gpu,
              "gpu: compute shader (float32); cpu: the double-precision reference (slow)"),
      input_("input", "A molecule with charges (PQR)"),
      volume_("volume", "The potential, float32, in the molecule's frame (Å)") {
    addProperty(spacing_);
    addProperty(padding_);
    addProperty(dielectric_);
    addProperty(ionicStrength_);
    addProperty(debyeLength_);
    addProperty(cutoff_);
    addProperty(minimumRadius_);
    addProperty(unit_);
    addProperty(device_);
    addPort(input_);
    addPort(volume_);
}

ChargeVolume::~ChargeVolume() = default;

void ChargeVolume::initializeResources() {
    programs_ = gl::ProgramCache::compute("molecule/potential.comp");
}

const gl::Program& ChargeVolume::program(bool cutoff, bool screened) {
    return programs_.get({{"STRATA_POTENTIAL_CUTOFF", cutoff ? "1" : "0"},
                          {"STRATA_POTENTIAL_SCREENED", screened ? "1" : "0"}});
}

PotentialParameters ChargeVolume::parameters() const {
    PotentialParameters params;
    params.dielectric = dielectric_.get();
    params.debyeLength =
        debyeLength_.get() > 0.0
            ? debyeLength_.get()
            : debyeLengthFor(ionicStrength_.get(), params.dielectric, params.temperature);
    params.cutoff = cutoff_.get();
    params.minimumRadius = minimumRadius_.get();
    params.unit = unit_.value();
    return params;
}

void ChargeVolume::potentialOnGpu(const std::vector<PointCharge>& charges, const Molecule& molecule,
                                  const PotentialGrid& grid, const PotentialParameters& params,
                                  float* out) {
    gl::Context::shared().makeCurrent();
    const bool useCutoff = params.cutoff > 0.0;
    const bool screened = params.debyeLength > 0.0;
    // Without a cutoff one cell holds every atom. With one, cells are half the cutoff wide:
    // the cells a voxel visits (those whose box comes within the cutoff) then lie inside the
    // cutoff sphere grown by one cell, at most 2.5 times its volume (Steiner's formula:
    // h^3 + 6 h^2 c + 3 pi h c^2 + 4/3 pi c^3 with h = c/2), against 6.4 times for the 27
    // cells as wide as the cutoff. At most 128 cells per axis, so tiny cutoffs cannot ask for
    // billions of cells.
    const glm::dvec3 extent = molecule.bounds().size();
    const double cellSize =
        useCutoff ? std::max(0.5 * params.cutoff, std::max({extent.x, extent.y, extent.z}) / 128.0)
                  : 1e30;
    const int cellReach = useCutoff ? static_cast<int>(std::ceil(params.cutoff / cellSize)) : 1;
    const CellLists cells = binAtoms(charges, grid.origin, cellSize);
    gl::Buffer atomBuffer, cellBuffer, valueBuffer;
    // Empty buffers cannot be bound; a dummy element keeps the bindings valid.
    atomBuffer.allocate(std::max<std::size_t>(cells.atoms.size(), 1) * sizeof(GpuAtom));
    if (!cells.atoms.empty())
        atomBuffer.upload(cells.atoms.data(), cells.atoms.size() * sizeof(GpuAtom));
    cellBuffer.allocate(cells.ranges);
    valueBuffer.allocate(grid.voxelCount() * sizeof(float));
    atomBuffer.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_POTENTIAL_ATOMS);
    cellBuffer.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_POTENTIAL_CELLS);
    valueBuffer.bindBase(GL_SHADER_STORAGE_BUFFER, STRATA_BINDING_POTENTIAL_VALUES);

    const gl::Program& p = program(useCutoff, screened);
    timers_.begin("potential");
    p.use();
    p.set("dimensions", grid.dimensions);
    p.set("spacing", float(grid.spacing));
    p.set("coulombFactor", float(coulombFactor(params)));
    p.set("inverseDebyeLength", screened ? float(1.0 / params.debyeLength) : 0.0f);
    p.set("atomCount", static_cast<unsigned>(cells.atoms.size()));
    p.set("cutoff", float(params.cutoff));
    p.set("switchStart", float(kSwitchStart * params.cutoff));
    p.set("cellDimensions", cells.dimensions);
    p.set("cellOrigin", glm::vec3(cells.origin));
    p.set("cellSize", float(cells.size));
    p.set("cellReach", cellReach);
    p.dispatchCovering(glm::uvec3(grid.dimensions));
    gl::memoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    timers_.end();
    valueBuffer.download(out, grid.voxelCount() * sizeof(float));
    for (const auto& [pass, ms] : timers_.collect())
        statistics_["gpuMilliseconds"][pass] = ms;
    statistics_["cells"] = {cells.dimensions.x, cells.dimensions.y, cells.dimensions.z};
}

void ChargeVolume::process() {
    const auto molecule = input_.getData();
    if (!molecule->hasCharges) {
        throw Error("ChargeVolume: molecule '" + molecule->name +
                    "' has no charges (read a PQR file; PDB files carry none)");
    }
    const PotentialParameters params = parameters();
    const PotentialGrid grid = gridAround(molecule->bounds(), spacing_.get(), padding_.get());
    const std::size_t voxels = grid.voxelCount();
    if (voxels > kMaxVoxels) {
        throw Error("ChargeVolume: a grid of " + std::to_string(grid.dimensions.x) + " x " +
                    std::to_string(grid.dimensions.y) + " x " + std::to_string(grid.dimensions.z) +
                    " voxels (spacing " + formatNumber(spacing_.get()) + " Å, padding " +
                    formatNumber(padding_.get()) + " Å) exceeds the limit of " +
                    std::to_string(kMaxVoxels) + " voxels; increase the spacing");
    }
    // Uncharged atoms add exactly nothing.
    std::vector<PointCharge> charges = chargesOf(*molecule, params.minimumRadius);
    std::erase_if(charges, [](const PointCharge& c) { return c.charge == 0.0; });

    auto volume = std::make_shared<Volume>();
    volume->dimensions = grid.dimensions;
    volume->components = 1;
    volume->format = VoxelFormat::Float32;
    volume->spacing = glm::dvec3(grid.spacing);
    volume->origin = grid.origin;
    volume->fieldName = "potential";
    volume->bytes.resize(voxels * sizeof(float));
    float* out = reinterpret_cast<float*>(volume->bytes.data());

    statistics_ = Json::object();
    if (device_.value() == Device::Cpu) {
        const std::vector<double> values = potentialOnGrid(charges, grid, params);
        for (std::size_t i = 0; i < voxels; ++i)
            out[i] = static_cast<float>(values[i]);
    } else {
        potentialOnGpu(charges, *molecule, grid, params, out);
    }
    volume->updateStatistics();
    if (volume->nonFiniteCount > 0) {
        // The clamping makes every term finite; a non-finite voxel means a broken shader or
        // driver, never data that could be shown.
        throw Error("ChargeVolume: " + std::to_string(volume->nonFiniteCount) +
                    " voxels are not finite");
    }
    statistics_["device"] = device_.get();
    statistics_["dimensions"] = {grid.dimensions.x, grid.dimensions.y, grid.dimensions.z};
    statistics_["voxels"] = voxels;
    statistics_["chargedAtoms"] = charges.size();
    statistics_["valueRange"] = {volume->valueRange.x, volume->valueRange.y};
    statistics_["unit"] = unit_.get();
    statistics_["debyeLength"] = params.debyeLength;
    volume_.setData(std::move(volume));
}

}  // namespace strata
