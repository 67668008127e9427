#include "vtk_mesh_writer.h"

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkPLYWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSTLWriter.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/srgb.h"
#include "io/vtk_messages.h"

namespace strata {

std::vector<std::string> vtkMeshWriterExtensions() {
    return {".vtp", ".stl", ".ply"};
}

static vtkSmartPointer<vtkPolyData> toPolyData(const Mesh& mesh) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToFloat();
    points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.positions.size()));
    auto normals = vtkSmartPointer<vtkFloatArray>::New();
    normals->SetName("Normals");
    normals->SetNumberOfComponents(3);
    normals->SetNumberOfTuples(static_cast<vtkIdType>(mesh.normals.size()));
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        const auto id = static_cast<vtkIdType>(i);
        points->SetPoint(id, mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z);
        normals->SetTuple3(id, mesh.normals[i].x, mesh.normals[i].y, mesh.normals[i].z);
    }
    auto polys = vtkSmartPointer<vtkCellArray>::New();
    for (const auto& t : mesh.triangles) {
        const vtkIdType ids[3] = {t.x, t.y, t.z};
        polys->InsertNextCell(3, ids);
    }
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetPolys(polys);
    poly->GetPointData()->SetNormals(normals);
    if (!mesh.scalars.empty()) {
        auto scalars = vtkSmartPointer<vtkFloatArray>::New();
        scalars->SetName("scalars");
        scalars->SetNumberOfTuples(static_cast<vtkIdType>(mesh.scalars.size()));
        for (std::size_t i = 0; i < mesh.scalars.size(); ++i) {
            scalars->SetValue(static_cast<vtkIdType>(i), mesh.scalars[i]);
        }
        poly->GetPointData()->AddArray(scalars);
    }
    if (!mesh.colors.empty()) {
        auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
        colors->SetName("RGBA");
        colors->SetNumberOfComponents(4);
        colors->SetNumberOfTuples(static_cast<vtkIdType>(mesh.colors.size()));
        for (std::size_t i = 0; i < mesh.colors.size(); ++i) {
            // Files hold display-encoded colours; the reader decodes them the same way.
            const glm::vec4 c = glm::clamp(mesh.colors[i], 0.0f, 1.0f);
            colors->SetTuple4(static_cast<vtkIdType>(i), std::round(linearToSrgb(c.r) * 255.0f),
                              std::round(linearToSrgb(c.g) * 255.0f),
                              std::round(linearToSrgb(c.b) * 255.0f), std::round(c.a * 255.0f));
        }
        poly->GetPointData()->SetScalars(colors);
    }
    return poly;
}

void writeVtkMesh(const Mesh& mesh, const std::string& path, const std::string& who) {
    mesh.validate(who);
    std::string extension = std::filesystem::path(path).extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
    const auto poly = toPolyData(mesh);
    writeFileAtomically(path, [&](const std::filesystem::path& temporary) {
        VtkMessageCapture messages;
        int ok = 0;
        if (extension == ".vtp") {
            auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
            writer->SetFileName(temporary.c_str());
            writer->SetInputData(poly);
            writer->SetDataModeToBinary();
            writer->SetCompressorTypeToZLib();
            ok = writer->Write();
        } else if (extension == ".stl") {
            auto writer = vtkSmartPointer<vtkSTLWriter>::New();
            writer->SetFileName(temporary.c_str());
            writer->SetInputData(poly);
            writer->SetFileTypeToBinary();
            ok = writer->Write();
        } else if (extension == ".ply") {
            auto writer = vtkSmartPointer<vtkPLYWriter>::New();
            writer->SetFileName(temporary.c_str());
            writer->SetInputData(poly);
            writer->SetFileTypeToBinary();
            ok = writer->Write();
        } else {
            throw Error(who + ": cannot write '" + path + "': unsupported extension '" + extension +
                        "' (supported: .vtp, .stl, .ply)");
        }
        if (ok != 1 || !std::filesystem::exists(temporary)) {
            throw Error(who + ": cannot write '" + path + "': " +
                        (messages.empty() ? std::string("the VTK writer failed") : messages.summary()));
        }
    });
}

}  // namespace strata
