#include "vtk_mesh_writer.h"
#include "vtk_polydata.h"

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "core/output_file.h"
#include "io/format_registry.h"
#include "io/reader_support.h"
#include "io/srgb.h"
#include "io/vtk_messages.h"

namespace strata {

vtkSmartPointer<vtkPolyData> toVtkPolyData(const Mesh& mesh) {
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

// Little-endian binary encoders for STL and PLY. Written here rather than with vtkSTLWriter and
// vtkPLYWriter: vtkSTLWriter can only write to a file (which would bypass writeOutputFile's
// checks), and VTK 9.1's vtkPLYWriter returns an empty string with WriteToOutputString on.
// Both formats are this short.
class LittleEndian {
public:
    explicit LittleEndian(std::string& bytes) : bytes_(bytes) {}
    void u8(std::uint8_t v) { bytes_.push_back(static_cast<char>(v)); }
    void u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i)
            u8(static_cast<std::uint8_t>((v >> (8 * i)) & 0xff));
    }
    void f32(float f) {
        std::uint32_t v;
        std::memcpy(&v, &f, 4);
        u32(v);
    }
    void vec3(const glm::vec3& v) {
        f32(v.x);
        f32(v.y);
        f32(v.z);
    }

private:
    std::string& bytes_;
};

// An 80-byte header, the triangle count, then per triangle its unit normal, three corners and
// a zero attribute word.
static std::string encodeBinaryStl(const Mesh& mesh) {
    std::string bytes(80, '\0');
    const std::string header = "binary STL written by Strata";
    bytes.replace(0, header.size(), header);
    bytes.reserve(bytes.size() + 4 + mesh.triangles.size() * 50);
    LittleEndian out(bytes);
    out.u32(static_cast<std::uint32_t>(mesh.triangles.size()));
    for (const auto& t : mesh.triangles) {
        const glm::vec3 a = mesh.positions[t.x], b = mesh.positions[t.y], c = mesh.positions[t.z];
        const glm::vec3 n = glm::cross(b - a, c - a);
        const float length = glm::length(n);
        out.vec3(length > 0.0f ? n / length : glm::vec3(0.0f));
        out.vec3(a);
        out.vec3(b);
        out.vec3(c);
        out.u8(0);
        out.u8(0);
    }
    return bytes;
}

// Vertices with normals (and 8-bit sRGB colours with alpha when the mesh has colours), then
// triangles as lists; the names vtkPLYReader and other tools read.
static std::string encodeBinaryPly(const Mesh& mesh) {
    const bool colors = !mesh.colors.empty();
    std::string bytes = "ply\nformat binary_little_endian 1.0\ncomment written by Strata\n";
    bytes += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
    bytes += "property float x\nproperty float y\nproperty float z\n";
    bytes += "property float nx\nproperty float ny\nproperty float nz\n";
    if (colors) {
        bytes +=
            "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
    }
    bytes += "element face " + std::to_string(mesh.triangles.size()) + "\n";
    bytes += "property list uchar int vertex_indices\nend_header\n";
    LittleEndian out(bytes);
    auto byte = [](float unit) {
        return static_cast<std::uint8_t>(std::round(glm::clamp(unit, 0.0f, 1.0f) * 255.0f));
    };
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        out.vec3(mesh.positions[i]);
        out.vec3(i < mesh.normals.size() ? mesh.normals[i] : glm::vec3(0.0f));
        if (colors) {
            const glm::vec4 c = glm::clamp(mesh.colors[i], 0.0f, 1.0f);
            out.u8(byte(linearToSrgb(c.r)));
            out.u8(byte(linearToSrgb(c.g)));
            out.u8(byte(linearToSrgb(c.b)));
            out.u8(byte(c.a));
        }
    }
    for (const auto& t : mesh.triangles) {
        out.u8(3);
        out.u32(static_cast<std::uint32_t>(t.x));
        out.u32(static_cast<std::uint32_t>(t.y));
        out.u32(static_cast<std::uint32_t>(t.z));
    }
    return bytes;
}

namespace {

std::string encodeVtp(const Mesh& mesh, const std::string& path, const std::string& who) {
    // VTK's XML writer encodes into a string, so writeOutputFile sees every byte.
    VtkMessageCapture messages;
    auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
    writer->WriteToOutputStringOn();
    writer->SetInputData(toVtkPolyData(mesh));
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToZLib();
    const int ok = writer->Write();
    std::string bytes = writer->GetOutputString();
    if (ok != 1 || bytes.empty()) {
        throw Error(who + ": cannot write '" + path + "': " +
                    (messages.empty() ? std::string("the VTK writer failed") : messages.summary()));
    }
    return bytes;
}

FormatRegistry<MeshWriterFormatInfo>& registry() {
    // Never destroyed: modules may read it at exit. A built-in format is one entry here (or
    // MeshWriterFormats::add from a module).
    static auto* instance = new FormatRegistry<MeshWriterFormatInfo>(
        "mesh writer format", "writer", "written",
        {{"VTP", {".vtp"}, "VTK XML polydata", encodeVtp},
         {"STL",
          {".stl"},
          "binary STL",
          [](const Mesh& mesh, const std::string&, const std::string&) {
              return encodeBinaryStl(mesh);
          }},
         {"PLY",
          {".ply"},
          "binary PLY",
          [](const Mesh& mesh, const std::string&, const std::string&) {
              return encodeBinaryPly(mesh);
          }}});
    return *instance;
}

}  // namespace

void MeshWriterFormats::add(MeshWriterFormatInfo info) {
    const bool hasEncoder = static_cast<bool>(info.encode);
    registry().add(std::move(info), hasEncoder);
}

std::vector<MeshWriterFormatInfo> MeshWriterFormats::all() {
    return registry().all();
}

std::vector<std::string> vtkMeshWriterExtensions() {
    return registry().extensions();
}

std::string meshWriterFormatsHelp() {
    return registry().help();
}

void writeVtkMesh(const Mesh& mesh, const std::string& path, const std::string& who) {
    mesh.validate(who);
    writeWithFormat(registry(), mesh, path, who);
}

}  // namespace strata
