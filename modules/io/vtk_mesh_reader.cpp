#include "vtk_mesh_reader.h"

#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkCellData.h>
#include <vtkCompositeDataGeometryFilter.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataSetReader.h>
#include <vtkDataSetSurfaceFilter.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataNormals.h>
#include <vtkSTLReader.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/logging.h"
#include "legacy_vtk_check.h"
#include "obj_reader.h"
#include "ply_reader.h"
#include "reader_support.h"
#include "srgb.h"
#include "vtk_cells.h"
#include "vtk_dataset_reader.h"
#include "vtk_messages.h"
#include "vtk_xml_check.h"

namespace strata {
namespace {

using Source = FileSource;

// vtkSTLReader reads as many triangles of a binary STL as the file holds and reports nothing
// when it is shorter than its header says.
void checkBinaryStl(const Source& source) {
    std::ifstream in(source.path, std::ios::binary);
    std::error_code ec;
    const auto size = static_cast<std::uint64_t>(std::filesystem::file_size(source.path, ec));
    char head[512] = {};
    in.read(head, sizeof head);
    const auto got = static_cast<std::size_t>(in.gcount());
    const std::string start(head, got);
    const auto first = start.find_first_not_of(" \t\r\n");
    const bool textual = first != std::string::npos && start.compare(first, 5, "solid") == 0 &&
                         std::all_of(start.begin(), start.end(), [](char c) {
                             return std::isprint(static_cast<unsigned char>(c)) ||
                                    std::isspace(static_cast<unsigned char>(c));
                         });
    if (size < 84) {
        if (textual) {
            return;
        }
        throw source.cannotRead("not an STL file (" + std::to_string(size) + " bytes)");
    }
    std::uint32_t count = 0;
    std::memcpy(&count, head + 80, 4);  // little endian, as the format prescribes
    const std::uint64_t expected = 84 + 50ull * count;
    if (expected <= size || textual) {
        return;
    }
    throw source.cannotRead("binary STL with " + std::to_string(count) + " triangles needs " +
                            std::to_string(expected) + " bytes, the file has " +
                            std::to_string(size) + ": the file ends early");
}

void throwOnMessages(const Source& source, const VtkMessageCapture& capture) {
    if (capture.empty()) {
        return;
    }
    if (capture.reportsTruncatedFile()) {
        throw source.cannotRead("the file ends early (" + capture.summary() + ")");
    }
    throw source.cannotRead(capture.summary());
}

vtkSmartPointer<vtkPolyData> polyDataFromObj(const ObjData& obj) {
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> points;
    points->SetDataTypeToFloat();
    points->SetNumberOfPoints(static_cast<vtkIdType>(obj.positions.size()));
    for (std::size_t i = 0; i < obj.positions.size(); ++i) {
        const auto& p = obj.positions[i];
        points->SetPoint(static_cast<vtkIdType>(i), p.x, p.y, p.z);
    }
    poly->SetPoints(points);
    vtkNew<vtkCellArray> polys;
    std::vector<vtkIdType> ids;
    for (const auto& polygon : obj.polygons) {
        ids.assign(polygon.begin(), polygon.end());
        polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    }
    poly->SetPolys(polys);
    if (!obj.normals.empty()) {
        vtkNew<vtkFloatArray> normals;
        normals->SetName("Normals");
        normals->SetNumberOfComponents(3);
        normals->SetNumberOfTuples(static_cast<vtkIdType>(obj.normals.size()));
        for (std::size_t i = 0; i < obj.normals.size(); ++i) {
            normals->SetTypedTuple(static_cast<vtkIdType>(i), &obj.normals[i].x);
        }
        poly->GetPointData()->SetNormals(normals);
    }
    if (!obj.colors.empty()) {
        // OBJ colours are display values like those of PLY; store them as 8-bit sRGB so that
        // every format's colours take the same path below.
        vtkNew<vtkUnsignedCharArray> colors;
        colors->SetName("RGB");
        colors->SetNumberOfComponents(3);
        colors->SetNumberOfTuples(static_cast<vtkIdType>(obj.colors.size()));
        for (std::size_t i = 0; i < obj.colors.size(); ++i) {
            for (int c = 0; c < 3; ++c) {
                const float v = std::clamp(obj.colors[i][c], 0.0f, 1.0f);
                colors->SetComponent(static_cast<vtkIdType>(i), c, std::round(v * 255.0f));
            }
        }
        poly->GetPointData()->SetScalars(colors);
    }
    return poly;
}

struct RawSurface {
    vtkSmartPointer<vtkPolyData> poly;
    std::size_t ignoredLines = 0;  // counted where the format keeps them out of the polydata
    std::size_t ignoredPoints = 0;
};

// The outer surface of any VTK XML data set or multiblock (vtk_dataset_reader.h).
RawSurface datasetSurface(const Source& source, VtkMessageCapture& capture, const SeriesTime& time,
                          SeriesInfo* series) {
    RawSurface raw;
    const VtkDataset dataset = readVtkXmlDataset(source, time, capture);
    if (series) {
        *series = dataset.series;
    }
    if (auto* poly = vtkPolyData::SafeDownCast(dataset.data)) {
        raw.poly = poly;
        return raw;
    }
    if (vtkCompositeDataSet::SafeDownCast(dataset.data)) {
        vtkNew<vtkCompositeDataGeometryFilter> surface;
        surface->SetInputData(dataset.data);
        surface->Update();
        throwOnMessages(source, capture);
        raw.poly = surface->GetOutput();
        return raw;
    }
    vtkNew<vtkDataSetSurfaceFilter> surface;
    surface->SetInputData(dataset.data);
    surface->Update();
    throwOnMessages(source, capture);
    raw.poly = surface->GetOutput();
    return raw;
}

RawSurface xmlPolySurface(const Source& source, VtkMessageCapture& capture, const SeriesTime&,
                          SeriesInfo*) {
    vtkNew<vtkXMLPolyDataReader> reader;
    if (!reader->CanReadFile(source.path.c_str())) {
        throw source.cannotRead("not a VTK XML polydata file (<VTKFile type=\"PolyData\">)");
    }
    try {
        checkVtkXmlFile(source.path);
    } catch (const Error& e) {
        throw source.cannotRead(e.what());
    }
    capture.clear();
    reader->SetFileName(source.path.c_str());
    reader->Update();
    if (!capture.errors().empty()) {
        throw source.cannotRead(capture.summary());
    }
    RawSurface raw;
    raw.poly = reader->GetOutput();
    return raw;
}

RawSurface legacySurface(const Source& source, VtkMessageCapture& capture, const SeriesTime&,
                         SeriesInfo*) {
    vtkNew<vtkDataSetReader> reader;
    reader->SetFileName(source.path.c_str());
    if (reader->ReadOutputType() < 0) {
        throw source.cannotRead(
            "not a legacy VTK data file (it must start with '# vtk DataFile Version')");
    }
    // VTK 9.1 reads past a short array and builds cells from whatever it got: a polydata
    // file cut inside POLYGONS crashes it. The check walks the file first.
    LegacyVtkSummary summary;
    try {
        summary = checkLegacyVtkFile(source.path);
    } catch (const Error& e) {
        throw source.cannotRead(e.what());
    }
    if (summary.dataset == "STRUCTURED_POINTS") {
        throw source.cannotRead(
            "the file holds image data (STRUCTURED_POINTS), not a surface; "
            "read it as a volume");
    }
    capture.clear();
    readLegacyFile(*reader);
    // vtkDataReader reports a file that ends early only as a warning.
    throwOnMessages(source, capture);
    vtkDataSet* data = reader->GetOutput();
    if (vtkImageData::SafeDownCast(data)) {
        throw source.cannotRead(
            "the file holds image data (STRUCTURED_POINTS), not a surface; "
            "read it as a volume");
    }
    RawSurface raw;
    raw.poly = vtkPolyData::SafeDownCast(data);
    if (!raw.poly && data) {
        // Unstructured, structured and rectilinear grids: their outer surface.
        vtkNew<vtkDataSetSurfaceFilter> surface;
        surface->SetInputData(data);
        surface->Update();
        throwOnMessages(source, capture);
        raw.poly = surface->GetOutput();
    }
    return raw;
}

RawSurface stlSurface(const Source& source, VtkMessageCapture& capture, const SeriesTime&,
                      SeriesInfo*) {
    checkBinaryStl(source);
    capture.clear();
    vtkNew<vtkSTLReader> reader;
    reader->SetFileName(source.path.c_str());
    reader->Update();
    throwOnMessages(source, capture);
    RawSurface raw;
    raw.poly = reader->GetOutput();
    return raw;
}

RawSurface plySurface(const Source& source, VtkMessageCapture&, const SeriesTime&, SeriesInfo*) {
    // Strata's own reader (ply_reader.h): VTK's crashes on malformed files.
    RawSurface raw;
    try {
        raw.poly = readPlyFile(source.path);
    } catch (const Error& e) {
        throw source.cannotRead(e.what());
    }
    return raw;
}

RawSurface objSurface(const Source& source, VtkMessageCapture&, const SeriesTime&, SeriesInfo*) {
    ObjData obj;
    try {
        obj = readObjFile(source.path);
    } catch (const Error& e) {
        throw source.cannotRead(e.what());
    }
    RawSurface raw;
    raw.ignoredLines = obj.lineCount;
    raw.ignoredPoints = obj.pointCount;
    raw.poly = polyDataFromObj(obj);
    return raw;
}

using SurfaceReader = RawSurface (*)(const Source&, VtkMessageCapture&, const SeriesTime&,
                                     SeriesInfo*);

// The surface formats readVtkMesh reads: each one registered as a mesh format (mesh_reader.h).
struct SurfaceFormat {
    MeshFormatInfo info;  // without its reader: readVtkMesh is every format's
    SurfaceReader surface;
};

const std::vector<SurfaceFormat>& surfaceFormats() {
    static const std::vector<SurfaceFormat> formats = {
        {{"VTK XML polydata", {".vtp"}, "VTK XML polydata", {}}, xmlPolySurface},
        {{"legacy VTK",
          {".vtk"},
          "legacy VTK polydata, or the outer surface of an unstructured, structured or "
          "rectilinear grid",
          {}},
         legacySurface},
        {{"STL", {".stl"}, "STL, binary or ASCII", {}}, stlSurface},
        {{"PLY", {".ply"}, "PLY, binary or ASCII, with vertex colours", {}}, plySurface},
        {{"OBJ", {".obj"}, "Wavefront OBJ, its faces (lines and points are ignored)", {}},
         objSurface},
        {{"VTK XML data sets",
          vtkXmlDatasetExtensions(),
          "the outer surface of a VTK XML grid or multiblock, a .pvd series at the time picked",
          {}},
         datasetSurface},
    };
    return formats;
}

RawSurface readSurface(const Source& source, const std::string& ext, VtkMessageCapture& capture,
                       const SeriesTime& time, SeriesInfo* series) {
    SurfaceReader surface = nullptr;
    for (const SurfaceFormat& format : surfaceFormats()) {
        const auto& exts = format.info.extensions;
        if (std::find(exts.begin(), exts.end(), ext) != exts.end())
            surface = format.surface;
    }
    if (!surface)  // checkReadableFile refused other extensions already
        throw source.fail("no VTK surface reader reads '" + ext + "'");
    RawSurface raw = surface(source, capture, time, series);
    if (!raw.poly || !raw.poly->GetPoints()) {
        // An empty file: reported as "contains no triangles" by the caller.
        if (raw.poly && raw.poly->GetNumberOfCells() == 0) {
            return raw;
        }
        throw source.cannotRead("the reader produced no geometry");
    }
    return raw;
}

// Later filters index the points with these ids unchecked; a corrupt file must fail here.
void checkConnectivity(const Source& source, vtkPolyData* poly) {
    if (const auto bad = findBadPointId(poly)) {
        throw source.cannotRead("a cell refers to point " + std::to_string(bad->id) + " of " +
                                std::to_string(bad->pointCount));
    }
}

// True when every normal can be normalised; files with zero or NaN normals get computed ones.
bool usableNormals(vtkDataArray* normals, vtkIdType pointCount) {
    if (!normals || normals->GetNumberOfComponents() != 3 ||
        normals->GetNumberOfTuples() != pointCount) {
        return false;
    }
    for (vtkIdType i = 0; i < pointCount; ++i) {
        double n[3];
        normals->GetTuple(i, n);
        const double len2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
        if (!std::isfinite(len2) || len2 == 0.0) {
            return false;
        }
    }
    return true;
}

vtkUnsignedCharArray* colorArray(vtkPointData* pd) {
    auto isColor = [](vtkDataArray* a) {
        return a && a->GetDataType() == VTK_UNSIGNED_CHAR &&
               (a->GetNumberOfComponents() == 3 || a->GetNumberOfComponents() == 4);
    };
    if (isColor(pd->GetScalars())) {
        return vtkUnsignedCharArray::SafeDownCast(pd->GetScalars());
    }
    for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
        if (isColor(pd->GetArray(i))) {
            return vtkUnsignedCharArray::SafeDownCast(pd->GetArray(i));
        }
    }
    return nullptr;
}

std::string ignoredCells(std::size_t lines, std::size_t vertices) {
    std::string text;
    if (lines > 0) {
        text += std::to_string(lines) + (lines == 1 ? " line" : " lines");
    }
    if (vertices > 0) {
        if (!text.empty()) {
            text += " and ";
        }
        text += std::to_string(vertices) + (vertices == 1 ? " vertex" : " vertices");
    }
    return text;
}

std::shared_ptr<Mesh> readMeshFile(const std::string& path, const std::string& scalarField,
                                   const std::string& who, const SeriesTime& time,
                                   SeriesInfo* series);

}  // namespace

std::vector<std::string> vtkMeshExtensions() {
    std::vector<std::string> extensions;
    for (const SurfaceFormat& format : surfaceFormats()) {
        extensions.insert(extensions.end(), format.info.extensions.begin(),
                          format.info.extensions.end());
    }
    return extensions;
}

std::vector<MeshFormatInfo> vtkMeshFormats() {
    std::vector<MeshFormatInfo> formats;
    for (const SurfaceFormat& format : surfaceFormats()) {
        MeshFormatInfo info = format.info;
        info.read = [](const std::string& path, const MeshReadOptions& options,
                       const std::string& who, SeriesInfo* series) {
            return readVtkMesh(path, options.scalarField, who, options.time, series);
        };
        formats.push_back(std::move(info));
    }
    return formats;
}

std::shared_ptr<Mesh> readVtkMesh(const std::string& path, const std::string& scalarField,
                                  const std::string& who) {
    return readVtkMesh(path, scalarField, who, SeriesTime{}, nullptr);
}

std::shared_ptr<Mesh> readVtkMesh(const std::string& path, const std::string& scalarField,
                                  const std::string& who, const SeriesTime& time,
                                  SeriesInfo* series) {
    checkReadableFile(path, vtkMeshExtensions(), who);
    return guardAllocations(path, who,
                            [&] { return readMeshFile(path, scalarField, who, time, series); });
}

namespace {

std::shared_ptr<Mesh> readMeshFile(const std::string& path, const std::string& scalarField,
                                   const std::string& who, const SeriesTime& time,
                                   SeriesInfo* series) {
    const Source source{path, who};
    VtkMessageCapture capture;
    RawSurface raw = readSurface(source, lowerExtension(path), capture, time, series);
    vtkPolyData* input = raw.poly;
    checkConnectivity(source, input);

    if (!scalarField.empty() &&
        !vtkDataArray::SafeDownCast(input->GetPointData()->GetAbstractArray(scalarField.c_str()))) {
        const auto fields = arrayNames(input->GetPointData());
        if (input->GetCellData()->GetAbstractArray(scalarField.c_str())) {
            throw source.fail("field '" + scalarField +
                              "' is cell data; vertex scalars need point data (fields: " +
                              listOrNone(fields) + ")");
        }
        throw source.fail("field '" + scalarField + "' not found (fields: " + listOrNone(fields) +
                          ")");
    }

    capture.clear();
    vtkNew<vtkTriangleFilter> triangulate;
    triangulate->SetInputData(input);
    triangulate->PassVertsOff();
    triangulate->PassLinesOff();
    triangulate->Update();
    vtkSmartPointer<vtkPolyData> surface = triangulate->GetOutput();
    if (surface->GetNumberOfPolys() == 0) {
        const std::string ignored =
            ignoredCells(static_cast<std::size_t>(input->GetNumberOfLines()) + raw.ignoredLines,
                         static_cast<std::size_t>(input->GetNumberOfVerts()) + raw.ignoredPoints);
        throw source.fail("contains no triangles" +
                          (ignored.empty() ? std::string()
                                           : " (only " + ignored + ", which meshes do not draw)"));
    }
    if (!usableNormals(surface->GetPointData()->GetNormals(), surface->GetNumberOfPoints())) {
        vtkNew<vtkPolyDataNormals> normals;
        normals->SetInputData(surface);
        normals->SplittingOff();
        normals->ConsistencyOn();
        normals->AutoOrientNormalsOff();
        normals->ComputePointNormalsOn();
        normals->ComputeCellNormalsOff();
        normals->Update();
        surface = normals->GetOutput();
    }
    if (!capture.errors().empty()) {
        throw source.fail("cannot process the surface: " + capture.summary());
    }
    for (const auto& warning : capture.warnings()) {
        Log::warn(who, "'" + path + "': " + warning);
    }

    auto mesh = std::make_shared<Mesh>();
    const vtkIdType pointCount = surface->GetNumberOfPoints();
    mesh->positions.resize(static_cast<std::size_t>(pointCount));
    mesh->normals.resize(static_cast<std::size_t>(pointCount));
    vtkDataArray* normals = surface->GetPointData()->GetNormals();
    for (vtkIdType i = 0; i < pointCount; ++i) {
        double p[3], n[3];
        surface->GetPoint(i, p);
        normals->GetTuple(i, n);
        mesh->positions[i] = glm::vec3(p[0], p[1], p[2]);
        // Points no triangle uses get no normal from vtkPolyDataNormals; any unit vector does.
        const glm::dvec3 normal(n[0], n[1], n[2]);
        const double length = glm::length(normal);
        mesh->normals[i] = length > 0.0 && std::isfinite(length) ? glm::vec3(normal / length)
                                                                 : glm::vec3(0.0f, 0.0f, 1.0f);
    }
    if (vtkUnsignedCharArray* colors = colorArray(surface->GetPointData())) {
        const int components = colors->GetNumberOfComponents();
        mesh->colors.resize(static_cast<std::size_t>(pointCount));
        for (vtkIdType i = 0; i < pointCount; ++i) {
            const unsigned char* c = colors->GetPointer(i * components);
            mesh->colors[i] =
                glm::vec4(srgbToLinear(c[0] / 255.0f), srgbToLinear(c[1] / 255.0f),
                          srgbToLinear(c[2] / 255.0f), components == 4 ? c[3] / 255.0f : 1.0f);
        }
    }
    if (!scalarField.empty()) {
        vtkDataArray* scalars = surface->GetPointData()->GetArray(scalarField.c_str());
        const int components = scalars->GetNumberOfComponents();
        mesh->scalars.resize(static_cast<std::size_t>(pointCount));
        for (vtkIdType i = 0; i < pointCount; ++i) {
            if (components == 1) {
                mesh->scalars[i] = static_cast<float>(scalars->GetComponent(i, 0));
                continue;
            }
            double sum = 0;
            for (int c = 0; c < components; ++c) {
                sum += scalars->GetComponent(i, c) * scalars->GetComponent(i, c);
            }
            mesh->scalars[i] = static_cast<float>(std::sqrt(sum));
        }
    }
    vtkCellArray* polys = surface->GetPolys();
    mesh->triangles.reserve(static_cast<std::size_t>(polys->GetNumberOfCells()));
    auto it = vtk::TakeSmartPointer(polys->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell()) {
        vtkIdType n = 0;
        const vtkIdType* ids = nullptr;
        it->GetCurrentCell(n, ids);
        // vtkTriangleFilter emits triangles only; the check guards the index arithmetic.
        if (n != 3) {
            continue;
        }
        mesh->triangles.emplace_back(ids[0], ids[1], ids[2]);
    }
    mesh->validate(who);
    return mesh;
}

}  // namespace

}  // namespace strata
