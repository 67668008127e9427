#include "iso_surface.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkTypeUInt16Array.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

#include "io/vtk_messages.h"

namespace strata {

const ProcessorInfo& IsoSurface::processorInfo() {
    static const ProcessorInfo info{
        "IsoSurface", "Iso Surface", "Geometry",
        "Extracts the surfaces where a scalar volume (or one component) equals the iso values "
        "(VTK flying edges), with normals from the volume gradient, in the volume's world frame."};
    return info;
}

IsoSurface::IsoSurface(std::string identifier)
    : Processor(std::move(identifier)),
      isoValue_("isoValue", "Iso value", 0.5, -1e30, 1e30, "The data value on the surface"),
      moreIsoValues_("moreIsoValues", "More iso values", {},
                     "Further iso values, each one more surface in the same mesh (vertex scalar: "
                     "the surface's iso value)"),
      component_("component", "Component", 0, 0, 3,
                 "Which component of a multi-component volume (LIC: 0 intensity, 1 speed)"),
      normals_(
          "normals", "Normals",
          {{Normals::Gradient, "gradient"}, {Normals::Triangles, "triangles"}}, Normals::Gradient,
          "gradient: from the volume gradient (smooth); triangles: area-weighted face normals"),
      volume_("volume", "A scalar volume"),
      mesh_("mesh", "The iso-surface in world coordinates") {
    addProperty(isoValue_);
    addProperty(moreIsoValues_);
    addProperty(component_);
    addProperty(normals_);
    addPort(volume_);
    addPort(mesh_);
}

struct IsoSurface::ImageCache {
    // Owned, not weak: the image may read the volume's bytes in place.
    std::shared_ptr<const Volume> volume;
    int component = -1;
    double lowestIso = 0;
    vtkSmartPointer<vtkImageData> image;
};

IsoSurface::~IsoSurface() = default;

namespace {

// Whether the volume must be copied (one component of several, or NaN/Inf to replace).
bool needsCopy(const Volume& volume) {
    return volume.components != 1 || volume.nonFiniteCount != 0;
}

// The volume's samples as VTK image data on the unit index grid (origin 0, spacing 1): the
// world transform, which may be oblique, is applied to the result instead. A single-component
// volume without NaN/Inf is copied as it is; otherwise one component goes into a float array
// with non-finite voxels set below every iso value.
vtkSmartPointer<vtkImageData> toIndexSpaceImage(const Volume& volume, int component,
                                                double lowestIso) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(volume.dimensions.x, volume.dimensions.y, volume.dimensions.z);
    vtkSmartPointer<vtkDataArray> array;
    const auto count = static_cast<vtkIdType>(volume.voxelCount());
    if (!needsCopy(volume)) {
        // Zero copy: VTK reads the volume's bytes in place (save = 1: it never frees them).
        // Flying edges only reads its input, and the image lives no longer than this call.
        void* bytes = const_cast<std::uint8_t*>(volume.bytes.data());
        switch (volume.format) {
            case VoxelFormat::Float32: {
                auto a = vtkSmartPointer<vtkFloatArray>::New();
                a->SetArray(static_cast<float*>(bytes), count, 1);
                array = a;
                break;
            }
            case VoxelFormat::UInt8: {
                auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
                a->SetArray(static_cast<unsigned char*>(bytes), count, 1);
                array = a;
                break;
            }
            case VoxelFormat::UInt16: {
                auto a = vtkSmartPointer<vtkTypeUInt16Array>::New();
                a->SetArray(static_cast<vtkTypeUInt16*>(bytes), count, 1);
                array = a;
                break;
            }
        }
    } else {
        auto floats = vtkSmartPointer<vtkFloatArray>::New();
        floats->SetNumberOfTuples(count);
        float* out = floats->GetPointer(0);
        double lowest = lowestIso;
        std::size_t i = 0;
        for (int z = 0; z < volume.dimensions.z; ++z) {
            for (int y = 0; y < volume.dimensions.y; ++y) {
                for (int x = 0; x < volume.dimensions.x; ++x, ++i) {
                    const double v = volume.value(x, y, z, component);
                    out[i] = static_cast<float>(v);
                    if (std::isfinite(v))
                        lowest = std::min(lowest, v);
                }
            }
        }
        // Strictly below every finite value and every iso value, and still a finite float.
        const float empty = static_cast<float>(
            std::max(lowest - std::max(1.0, std::abs(lowest)), -static_cast<double>(FLT_MAX)));
        for (vtkIdType k = 0; k < count; ++k) {
            if (!std::isfinite(out[k]))
                out[k] = empty;
        }
        array = floats;
    }
    array->SetName("values");
    image->GetPointData()->SetScalars(array);
    return image;
}

struct Conversion {
    std::size_t welded = 0;
    std::size_t dropped = 0;
    bool degenerateNormal = false;
};

// VTK's arrays as float triples (flying edges writes float points and normals; anything else
// is copied).
const float* floatTriples(vtkDataArray* array, std::vector<float>& storage) {
    if (auto* f = vtkFloatArray::FastDownCast(array); f && f->GetNumberOfComponents() == 3) {
        return f->GetPointer(0);
    }
    storage.resize(static_cast<std::size_t>(array->GetNumberOfTuples()) * 3);
    for (vtkIdType i = 0; i < array->GetNumberOfTuples(); ++i) {
        double t[3];
        array->GetTuple(i, t);
        for (int c = 0; c < 3; ++c)
            storage[static_cast<std::size_t>(i) * 3 + c] = static_cast<float>(t[c]);
    }
    return storage.data();
}

template <typename Ids>
void appendTriangles(const Ids* ids, vtkIdType triangles,
                     const std::vector<unsigned>* representative, Mesh& mesh, Conversion& stats) {
    mesh.triangles.reserve(static_cast<std::size_t>(triangles));
    if (!representative) {
        for (vtkIdType t = 0; t < triangles; ++t) {
            mesh.triangles.emplace_back(static_cast<unsigned>(ids[3 * t]),
                                        static_cast<unsigned>(ids[3 * t + 1]),
                                        static_cast<unsigned>(ids[3 * t + 2]));
        }
        return;
    }
    for (vtkIdType t = 0; t < triangles; ++t) {
        const glm::uvec3 tri((*representative)[static_cast<std::size_t>(ids[3 * t])],
                             (*representative)[static_cast<std::size_t>(ids[3 * t + 1])],
                             (*representative)[static_cast<std::size_t>(ids[3 * t + 2])]);
        if (tri.x == tri.y || tri.y == tri.z || tri.x == tri.z) {
            ++stats.dropped;
            continue;
        }
        mesh.triangles.push_back(tri);
    }
}

// Flying edges' output (index space) into the world frame. This loop is all the processor adds
// to the VTK call, so it reads VTK's arrays directly instead of through per-point virtual calls.
// The samples flying edges saw (the VTK image's array: 8-bit, 16-bit or float), read as
// double without a virtual call per sample.
class SampleReader {
public:
    explicit SampleReader(vtkDataArray& array) : array_(array), type_(array.GetDataType()) {
        data_ = array.GetVoidPointer(0);
    }
    double operator()(std::size_t i) const {
        switch (type_) {
            case VTK_UNSIGNED_CHAR:
                return static_cast<const unsigned char*>(data_)[i];
            case VTK_UNSIGNED_SHORT:
                return static_cast<const unsigned short*>(data_)[i];
            case VTK_FLOAT:
                return static_cast<const float*>(data_)[i];
            default:
                return array_.GetTuple1(vtkIdType(i));
        }
    }

private:
    vtkDataArray& array_;
    int type_;
    const void* data_;
};

// The whole grid's index point of a vertex on the grid edge it lies on (the axis where p, its
// index in this volume, is not whole), from the edge's two samples in double: offset + i0 + t,
// the integers added first so that a piece and the whole grid compute the same double; p
// itself (moved by the offset) on a grid point or where no edge fits.
glm::dvec3 edgePoint(const SampleReader& samples, glm::ivec3 dims, glm::ivec3 offset, glm::vec3 p,
                     double iso) {
    int axis = -1, fractional = 0;
    for (int a = 0; a < 3; ++a) {
        if (p[a] != std::floor(p[a])) {
            axis = a;
            ++fractional;
        }
    }
    glm::ivec3 i0(glm::floor(p)), i1 = i0;
    if (fractional == 1)
        i1[axis] += 1;
    if (fractional != 1 || glm::any(glm::lessThan(i0, glm::ivec3(0))) ||
        glm::any(glm::greaterThanEqual(i1, dims))) {
        glm::dvec3 q(p);
        for (int a = 0; a < 3; ++a)
            q[a] = p[a] == std::floor(p[a]) ? double(i0[a] + offset[a]) : double(offset[a]) + p[a];
        return q;
    }
    auto index = [&](glm::ivec3 i) {
        return (std::size_t(i.z) * std::size_t(dims.y) + std::size_t(i.y)) * std::size_t(dims.x) +
               std::size_t(i.x);
    };
    const double s0 = samples(index(i0)), s1 = samples(index(i1));
    glm::dvec3 q(i0 + offset);
    if (s1 != s0)
        q[axis] += std::clamp((iso - s0) / (s1 - s0), 0.0, 1.0);
    else
        q[axis] = double(offset[axis]) + p[axis];
    return q;
}

// The iso value of `values` nearest to a vertex's interpolated scalar.
double nearestIso(const std::vector<double>& values, double scalar) {
    double best = values.front();
    for (double v : values) {
        if (std::abs(v - scalar) < std::abs(best - scalar))
            best = v;
    }
    return best;
}

Conversion convert(vtkPolyData& surface, vtkImageData& image, const Volume& volume,
                   const std::vector<double>& values, bool gradientNormals, Mesh& mesh) {
    Conversion stats;
    const vtkIdType pointCount = surface.GetNumberOfPoints();
    if (pointCount == 0)
        return stats;
    const auto n = static_cast<std::size_t>(pointCount);
    std::vector<float> pointStorage, normalStorage;
    const float* points = floatTriples(surface.GetPoints()->GetData(), pointStorage);
    vtkDataArray* normalArray = gradientNormals ? surface.GetPointData()->GetNormals() : nullptr;
    const float* normals = normalArray ? floatTriples(normalArray, normalStorage) : nullptr;
    vtkDataArray* scalars = values.size() > 1 ? surface.GetPointData()->GetScalars() : nullptr;

    const glm::ivec3 dims = volume.dimensions;
    const glm::dmat4 indexToWorld = volume.indexToWorld();
    const glm::dmat3 linear(indexToWorld);
    const glm::dvec3 origin(indexToWorld[3]);
    // Every vertex is placed again from its edge: t = (iso - s0) / (s1 - s0) in double from the
    // two samples, at the whole grid's index offset + i + t (a piece's offset; 0 for a whole
    // volume), from the whole grid's origin. VTK computes i + t in float in the volume's own
    // index, which rounds differently in a piece than in the whole grid, so a data-parallel
    // rank's copy of a triangle near a brick face would differ in the last bit from its
    // neighbour's and from one process's, and a fragment on the face could land in both bricks
    // or neither, or a silhouette pixel flip (measured before: one pixel of 160 000 off by 0.17
    // on the 640^3 ball). Placed so, pieces and the whole grid give the same vertices (tested).
    const SampleReader samples(*image.GetPointData()->GetScalars());
    const glm::ivec3 offset = volume.piece ? volume.piece->offset : glm::ivec3(0);
    const glm::dvec3 wholeOrigin = volume.piece ? volume.piece->wholeOrigin : origin;
    // Normals transform with the inverse transpose of the linear part (non-uniform spacing).
    const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(linear));

    // reserve + push_back rather than resize: resize would zero the arrays first, a second
    // pass over memory that costs as much as the conversion itself.
    mesh.positions.reserve(n);
    if (normals)
        mesh.normals.reserve(n);
    if (scalars) {
        mesh.scalars.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            mesh.scalars[i] = static_cast<float>(scalars->GetTuple1(static_cast<vtkIdType>(i)));
    }
    // One thread: splitting this loop over std::threads was slower on two cores, where
    // VTK's TBB workers still spin after flying edges (measured in bench_flow).
    // Axis-aligned with equal spacing (the common case): normals keep their direction.
    const bool uniformScale = volume.orientation == glm::dmat3(1.0) &&
                              volume.spacing.x == volume.spacing.y &&
                              volume.spacing.y == volume.spacing.z;
    // Vertices exactly on a grid point (an iso value equal to the sample there) may come once
    // per cut edge; they are collected as (grid index, vertex) and merged below.
    std::vector<std::pair<std::size_t, unsigned>> onGrid;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 p(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
        if (p.x == std::floor(p.x) && p.y == std::floor(p.y) && p.z == std::floor(p.z)) {
            const std::size_t key =
                (static_cast<std::size_t>(p.z) * dims.y + static_cast<std::size_t>(p.y)) * dims.x +
                static_cast<std::size_t>(p.x);
            onGrid.emplace_back(key, static_cast<unsigned>(i));
        }
        const double iso =
            scalars ? nearestIso(values, scalars->GetTuple1(vtkIdType(i))) : values.front();
        mesh.positions.emplace_back(wholeOrigin +
                                    linear * edgePoint(samples, dims, offset, p, iso));
        if (normals) {
            const glm::vec3 nIndex(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
            const glm::vec3 world =
                uniformScale ? nIndex : glm::vec3(normalMatrix * glm::dvec3(nIndex));
            const float length2 = glm::dot(world, world);
            const bool usable = length2 > 0 && std::isfinite(length2);
            stats.degenerateNormal = stats.degenerateNormal || !usable;
            mesh.normals.push_back(usable ? world / std::sqrt(length2) : glm::vec3(0.0f));
        }
    }
    // The first vertex on a grid point stands for all of them. Sorting beats a hash map here:
    // a surface through many samples has tens of thousands of such vertices.
    std::vector<unsigned> representative;
    std::sort(onGrid.begin(), onGrid.end());
    for (std::size_t k = 1; k < onGrid.size(); ++k) {
        if (onGrid[k].first != onGrid[k - 1].first)
            continue;
        if (representative.empty()) {
            representative.resize(n);
            for (std::size_t v = 0; v < n; ++v)
                representative[v] = static_cast<unsigned>(v);
        }
        // Sorted by (key, vertex): the run's first entry has the smallest vertex id.
        representative[onGrid[k].second] = representative[onGrid[k - 1].second];
        ++stats.welded;
    }
    if (!representative.empty()) {
        // Drop the duplicates, keeping the order of the rest; representative becomes the map
        // from VTK's ids to the kept ones (a duplicate's representative comes before it).
        unsigned kept = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (representative[i] != i) {
                representative[i] = representative[representative[i]];
                continue;
            }
            representative[i] = kept;
            mesh.positions[kept] = mesh.positions[i];
            if (normals)
                mesh.normals[kept] = mesh.normals[i];
            if (!mesh.scalars.empty())
                mesh.scalars[kept] = mesh.scalars[i];
            ++kept;
        }
        mesh.positions.resize(kept);
        if (normals)
            mesh.normals.resize(kept);
        if (!mesh.scalars.empty())
            mesh.scalars.resize(kept);
    }

    vtkCellArray* polys = surface.GetPolys();
    const vtkIdType cells = polys->GetNumberOfCells();
    const std::vector<unsigned>* remap = representative.empty() ? nullptr : &representative;
    if (polys->GetNumberOfConnectivityIds() == 3 * cells) {
        // Triangles only (what flying edges makes): the connectivity is a flat id list.
        if (polys->IsStorage64Bit()) {
            appendTriangles(polys->GetConnectivityArray64()->GetPointer(0), cells, remap, mesh,
                            stats);
        } else {
            appendTriangles(polys->GetConnectivityArray32()->GetPointer(0), cells, remap, mesh,
                            stats);
        }
    } else {
        std::vector<vtkIdType> ids;
        const vtkIdType* cell = nullptr;
        vtkIdType count = 0;
        for (polys->InitTraversal(); polys->GetNextCell(count, cell);) {
            if (count == 3)
                ids.insert(ids.end(), cell, cell + 3);
        }
        appendTriangles(ids.data(), static_cast<vtkIdType>(ids.size() / 3), remap, mesh, stats);
    }
    return stats;
}

}  // namespace

void IsoSurface::process() {
    const auto volume = volume_.getData();
    const int component = component_.get();
    if (component >= volume->components) {
        throw Error("IsoSurface: component " + std::to_string(component) + " of volume '" +
                    volume->fieldName + "', which has " + std::to_string(volume->components) +
                    (volume->components == 1 ? " component" : " components"));
    }
    std::vector<double> values = moreIsoValues_.get();
    values.push_back(isoValue_.get());
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());

    auto mesh = std::make_shared<Mesh>();
    welded_ = droppedTriangles_ = 0;
    const glm::ivec3 dims = volume->dimensions;
    if (dims.x < 2 || dims.y < 2 || dims.z < 2) {
        // No cells: nothing to cut (a slice or a line of samples).
        mesh_.setData(std::move(mesh));
        return;
    }

    VtkMessageCapture vtkMessages;
    auto flyingEdges = vtkSmartPointer<vtkFlyingEdges3D>::New();
    if (!cache_)
        cache_ = std::make_unique<ImageCache>();
    const double lowestIso = needsCopy(*volume) ? values.front() : 0.0;
    if (cache_->volume != volume || cache_->component != component ||
        cache_->lowestIso != lowestIso) {
        cache_->image = toIndexSpaceImage(*volume, component, values.front());
        cache_->volume = volume;
        cache_->component = component;
        cache_->lowestIso = lowestIso;
    }
    flyingEdges->SetInputData(cache_->image);
    flyingEdges->SetNumberOfContours(static_cast<int>(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i)
        flyingEdges->SetValue(static_cast<int>(i), values[i]);
    const bool gradientNormals = normals_.value() == Normals::Gradient;
    flyingEdges->SetComputeNormals(gradientNormals);
    flyingEdges->SetComputeGradients(false);
    flyingEdges->SetComputeScalars(values.size() > 1);
    flyingEdges->Update();
    if (!vtkMessages.errors().empty()) {
        throw Error("IsoSurface: VTK flying edges failed: " + vtkMessages.summary());
    }
    vtkPolyData* surface = flyingEdges->GetOutput();
    const Conversion conversion =
        convert(*surface, *cache_->image, *volume, values, gradientNormals, *mesh);
    welded_ = conversion.welded;
    droppedTriangles_ = conversion.dropped;
    if (!gradientNormals || mesh->normals.size() != mesh->positions.size()) {
        mesh->computeNormals();
    } else if (conversion.degenerateNormal) {
        // A vanishing gradient (a flat region touching the surface) has no direction; the
        // triangles around the vertex still have one.
        Mesh faces = *mesh;
        faces.computeNormals();
        for (std::size_t i = 0; i < mesh->normals.size(); ++i) {
            if (mesh->normals[i] == glm::vec3(0.0f))
                mesh->normals[i] = faces.normals[i];
        }
    }
    mesh_.setData(std::move(mesh));
}

Json IsoSurface::statistics() const {
    Json j = Json::object();
    if (const auto& m = mesh_.getData()) {
        j["vertices"] = m->positions.size();
        j["triangles"] = m->triangles.size();
        j["weldedVertices"] = welded_;
        j["droppedTriangles"] = droppedTriangles_;
    }
    return j;
}

}  // namespace strata
