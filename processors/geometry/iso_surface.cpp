#include "iso_surface.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkTypeUInt16Array.h>
#include <vtkUnsignedCharArray.h>

#include <cstring>

#include "core/strings.h"

namespace strata {

const ProcessorInfo& IsoSurface::processorInfo() {
    static const ProcessorInfo info{
        "IsoSurface", "Iso Surface", "Geometry",
        "Extracts the surface where a scalar volume equals the iso value (VTK flying edges), "
        "with normals from the volume gradient, in the volume's world frame."};
    return info;
}

IsoSurface::IsoSurface(std::string identifier)
    : Processor(std::move(identifier)),
      isoValue_("isoValue", "Iso value", 0.5, -1e30, 1e30, "The data value on the surface"),
      normals_("normals", "Normals", {"gradient", "triangles"}, "gradient",
               "gradient: from the volume gradient (smooth); triangles: area-weighted face normals"),
      volume_("volume", "A scalar volume"),
      mesh_("mesh", "The iso-surface in world coordinates") {
    addProperty(isoValue_);
    addProperty(normals_);
    addPort(volume_);
    addPort(mesh_);
}

// The volume's samples as VTK image data on the unit index grid (origin 0, spacing 1): the
// world transform, which may be oblique, is applied to the result instead.
static vtkSmartPointer<vtkImageData> toIndexSpaceImage(const Volume& volume) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(volume.dimensions.x, volume.dimensions.y, volume.dimensions.z);
    vtkSmartPointer<vtkDataArray> array;
    switch (volume.format) {
        case VoxelFormat::Float32: array = vtkSmartPointer<vtkFloatArray>::New(); break;
        case VoxelFormat::UInt8: array = vtkSmartPointer<vtkUnsignedCharArray>::New(); break;
        case VoxelFormat::UInt16: array = vtkSmartPointer<vtkTypeUInt16Array>::New(); break;
    }
    array->SetName("values");
    array->SetNumberOfComponents(1);
    array->SetNumberOfTuples(static_cast<vtkIdType>(volume.voxelCount()));
    std::memcpy(array->GetVoidPointer(0), volume.bytes.data(), volume.bytes.size());
    image->GetPointData()->SetScalars(array);
    return image;
}

void IsoSurface::process() {
    const auto volume = volume_.getData();
    if (volume->components != 1) {
        throw Error("IsoSurface: volume '" + volume->fieldName + "' has " +
                    std::to_string(volume->components) + " components, expected 1");
    }
    auto flyingEdges = vtkSmartPointer<vtkFlyingEdges3D>::New();
    flyingEdges->SetInputData(toIndexSpaceImage(*volume));
    flyingEdges->SetValue(0, isoValue_.get());
    const bool gradientNormals = normals_.get() == "gradient";
    flyingEdges->SetComputeNormals(gradientNormals);
    flyingEdges->SetComputeGradients(false);
    flyingEdges->SetComputeScalars(false);
    flyingEdges->Update();
    vtkPolyData* surface = flyingEdges->GetOutput();

    auto mesh = std::make_shared<Mesh>();
    const glm::dmat4 indexToWorld = volume->indexToWorld();
    // Normals transform with the inverse transpose of the linear part (non-uniform spacing).
    const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(glm::dmat3(indexToWorld)));
    const vtkIdType pointCount = surface->GetNumberOfPoints();
    mesh->positions.reserve(static_cast<std::size_t>(pointCount));
    vtkDataArray* normals = surface->GetPointData()->GetNormals();
    for (vtkIdType i = 0; i < pointCount; ++i) {
        double p[3];
        surface->GetPoint(i, p);
        mesh->positions.emplace_back(indexToWorld * glm::dvec4(p[0], p[1], p[2], 1.0));
        if (gradientNormals && normals) {
            double n[3];
            normals->GetTuple(i, n);
            const glm::dvec3 world = normalMatrix * glm::dvec3(n[0], n[1], n[2]);
            const double length = glm::length(world);
            mesh->normals.emplace_back(length > 0 ? world / length : glm::dvec3(0, 0, 1));
        }
    }
    vtkCellArray* polys = surface->GetPolys();
    mesh->triangles.reserve(static_cast<std::size_t>(polys->GetNumberOfCells()));
    const vtkIdType* ids = nullptr;
    vtkIdType count = 0;
    for (polys->InitTraversal(); polys->GetNextCell(count, ids);) {
        if (count == 3) {
            mesh->triangles.push_back({static_cast<unsigned>(ids[0]), static_cast<unsigned>(ids[1]),
                                       static_cast<unsigned>(ids[2])});
        }
    }
    if (!gradientNormals || mesh->normals.size() != mesh->positions.size()) mesh->computeNormals();
    mesh_.setData(std::move(mesh));
}

Json IsoSurface::statistics() const {
    Json j = Json::object();
    if (const auto& m = mesh_.getData()) {
        j["vertices"] = m->positions.size();
        j["triangles"] = m->triangles.size();
    }
    return j;
}

}  // namespace strata
