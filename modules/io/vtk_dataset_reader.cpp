#include "vtk_dataset_reader.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCompositeDataIterator.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataSet.h>
#include <vtkInformation.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLMultiBlockDataReader.h>
#include <vtkXMLPImageDataReader.h>
#include <vtkXMLPPolyDataReader.h>
#include <vtkXMLPRectilinearGridReader.h>
#include <vtkXMLPStructuredGridReader.h>
#include <vtkXMLPUnstructuredGridReader.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLRectilinearGridReader.h>
#include <vtkXMLStructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>

#include "core/error.h"
#include "core/strings.h"
#include "vtk_cells.h"
#include "vtk_messages.h"
#include "vtk_xml_check.h"

namespace strata {
namespace {

// What an extension promises: the <VTKFile type> and, for parallel files, the type of their
// pieces; the reader that reads it.
struct Format {
    std::string type;
    std::string pieceType;  // empty: not a parallel file
    std::function<vtkSmartPointer<vtkXMLReader>()> reader;
};

template <typename Reader>
std::function<vtkSmartPointer<vtkXMLReader>()> make() {
    return [] { return vtkSmartPointer<vtkXMLReader>(vtkSmartPointer<Reader>::New()); };
}

const std::map<std::string, Format>& formats() {
    static const std::map<std::string, Format> table = {
        {".vtu", {"UnstructuredGrid", "", make<vtkXMLUnstructuredGridReader>()}},
        {".vtr", {"RectilinearGrid", "", make<vtkXMLRectilinearGridReader>()}},
        {".vts", {"StructuredGrid", "", make<vtkXMLStructuredGridReader>()}},
        {".vti", {"ImageData", "", make<vtkXMLImageDataReader>()}},
        {".vtp", {"PolyData", "", make<vtkXMLPolyDataReader>()}},
        {".pvtu", {"PUnstructuredGrid", "UnstructuredGrid", make<vtkXMLPUnstructuredGridReader>()}},
        {".pvtr", {"PRectilinearGrid", "RectilinearGrid", make<vtkXMLPRectilinearGridReader>()}},
        {".pvts", {"PStructuredGrid", "StructuredGrid", make<vtkXMLPStructuredGridReader>()}},
        {".pvti", {"PImageData", "ImageData", make<vtkXMLPImageDataReader>()}},
        {".pvtp", {"PPolyData", "PolyData", make<vtkXMLPPolyDataReader>()}},
        {".vtm", {"vtkMultiBlockDataSet", "", make<vtkXMLMultiBlockDataReader>()}},
    };
    return table;
}

// Blocks of a .vtm may name further .vtm files; VTK follows them without a limit.
constexpr int kMaxNesting = 8;

std::string relativeTo(const std::string& file, const std::string& named) {
    const std::filesystem::path p(named);
    if (p.is_absolute()) {
        return named;
    }
    return (std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}

VtkXmlReferences references(const std::string& path) {
    if (const auto problem = notARegularFile(path)) {
        throw Error(*problem);
    }
    return readVtkXmlReferences(path);
}

// Checks `path` (a file of extension `ext`, type `format.type`) and everything it names;
// throws Error("<what>") without the file's name, which the caller adds.
void checkTree(const std::string& path, const std::string& ext, int depth) {
    const Format& format = formats().at(ext);
    const VtkXmlReferences refs = references(path);
    if (refs.type != format.type) {
        throw Error("the file holds a VTK XML " + refs.type + ", expected " + format.type +
                    " (as its extension " + ext + " says)");
    }
    if (!format.pieceType.empty()) {
        if (refs.files.empty()) {
            throw Error("the file names no pieces (<Piece Source=\"...\"/>)");
        }
        const std::size_t n = refs.files.size();
        for (std::size_t i = 0; i < n; ++i) {
            const std::string piece = relativeTo(path, refs.files[i].file);
            const std::string label = "piece " + std::to_string(i + 1) + " of " +
                                      std::to_string(n) + " '" + refs.files[i].file + "'";
            try {
                const VtkXmlReferences pieceRefs = references(piece);
                if (pieceRefs.type != format.pieceType) {
                    throw Error("it holds a VTK XML " + pieceRefs.type + ", expected " +
                                format.pieceType);
                }
                auto missing = [&](const std::vector<std::string>& declared,
                                   const std::vector<std::string>& held, const char* kind) {
                    for (const auto& name : declared) {
                        if (std::find(held.begin(), held.end(), name) == held.end()) {
                            throw Error(std::string("it has no ") + kind + " array '" + name +
                                        "', which the " + ext + " declares (it has: " +
                                        (held.empty() ? std::string("none") : joinList(held)) +
                                        ")");
                        }
                    }
                };
                missing(refs.pointArrays, pieceRefs.pointArrays, "point-data");
                missing(refs.cellArrays, pieceRefs.cellArrays, "cell-data");
                checkVtkXmlFile(piece);
            } catch (const Error& e) {
                throw Error(label + ": " + e.what());
            }
        }
        return;
    }
    if (ext == ".vtm") {
        if (depth >= kMaxNesting) {
            throw Error("multiblock files nest more than " + std::to_string(kMaxNesting) + " deep");
        }
        const std::size_t n = refs.files.size();
        for (std::size_t i = 0; i < n; ++i) {
            const std::string block = relativeTo(path, refs.files[i].file);
            const std::string label = "block " + std::to_string(i + 1) + " of " +
                                      std::to_string(n) + " '" + refs.files[i].file + "'";
            std::string blockExt = std::filesystem::path(block).extension().string();
            std::transform(blockExt.begin(), blockExt.end(), blockExt.begin(),
                           [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
            if (!formats().contains(blockExt)) {
                throw Error(label + ": unsupported file type '" + blockExt + "'");
            }
            try {
                checkTree(block, blockExt, depth + 1);
            } catch (const Error& e) {
                throw Error(label + ": " + e.what());
            }
        }
        return;
    }
    checkVtkXmlFile(path);
}

void collectArrays(vtkDataObject* data, std::vector<std::string>& points,
                   std::vector<std::string>& cells) {
    auto add = [](vtkFieldData* fields, std::vector<std::string>& names) {
        for (const auto& name : arrayNames(fields)) {
            if (std::find(names.begin(), names.end(), name) == names.end()) {
                names.push_back(name);
            }
        }
    };
    if (auto* set = vtkDataSet::SafeDownCast(data)) {
        add(set->GetPointData(), points);
        add(set->GetCellData(), cells);
    } else if (auto* composite = vtkCompositeDataSet::SafeDownCast(data)) {
        auto it = vtk::TakeSmartPointer(composite->NewIterator());
        for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem()) {
            collectArrays(it->GetCurrentDataObject(), points, cells);
        }
    }
}

// VTK's filters index points with the cells' ids unchecked; a corrupt file must fail here.
void checkCells(vtkDataObject* data) {
    if (auto* composite = vtkCompositeDataSet::SafeDownCast(data)) {
        auto it = vtk::TakeSmartPointer(composite->NewIterator());
        for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem()) {
            checkCells(it->GetCurrentDataObject());
        }
        return;
    }
    const auto refuse = [](const BadPointId& bad) {
        throw Error("cell " + std::to_string(bad.cell) + " refers to point " +
                    std::to_string(bad.id) + " of " + std::to_string(bad.pointCount));
    };
    if (auto* grid = vtkUnstructuredGrid::SafeDownCast(data)) {
        vtkCellArray* cells = grid->GetCells();
        vtkUnsignedCharArray* types = grid->GetCellTypesArray();
        const vtkIdType count = cells ? cells->GetNumberOfCells() : 0;
        if (count > 0 && (!types || types->GetNumberOfTuples() != count)) {
            throw Error("the grid has " + std::to_string(count) + " cells but " +
                        std::to_string(types ? types->GetNumberOfTuples() : 0) + " cell types");
        }
        for (vtkIdType c = 0; c < count; ++c) {
            const int type = types->GetValue(c);
            if (type <= VTK_EMPTY_CELL || type >= VTK_NUMBER_OF_CELL_TYPES ||
                type == VTK_POLYHEDRON) {
                throw Error("cell " + std::to_string(c) + " has the unsupported type " +
                            std::to_string(type));
            }
        }
        if (const auto bad = findBadPointId(cells, grid->GetNumberOfPoints()))
            refuse(*bad);
    } else if (auto* poly = vtkPolyData::SafeDownCast(data)) {
        if (const auto bad = findBadPointId(poly))
            refuse(*bad);
    }
}

}  // namespace

std::vector<std::string> vtkXmlDatasetExtensions() {
    return {".vtu", ".pvtu", ".vtr", ".pvtr", ".vts", ".pvts", ".pvti", ".pvtp", ".vtm", ".pvd"};
}

const std::vector<EnumProperty<SeriesTime::Mode>::Choice>& seriesTimeModes() {
    static const std::vector<EnumProperty<SeriesTime::Mode>::Choice> modes = {
        {SeriesTime::Mode::Index, "index"}, {SeriesTime::Mode::Value, "value"}};
    return modes;
}

std::vector<SeriesStep> readPvdSeries(const std::string& path, const std::string& who) {
    const FileSource source{path, who};
    VtkXmlReferences refs;
    try {
        refs = references(path);
    } catch (const Error& e) {
        throw source.cannotRead(e.what());
    }
    if (refs.type != "Collection") {
        throw source.cannotRead("the file holds a VTK XML " + refs.type +
                                ", expected a Collection (as its extension .pvd says)");
    }
    if (refs.files.empty()) {
        throw source.cannotRead("the series names no steps (<DataSet file=\"...\"/>)");
    }
    std::vector<SeriesStep> steps;
    const std::size_t n = refs.files.size();
    for (std::size_t i = 0; i < n; ++i) {
        SeriesStep step{relativeTo(path, refs.files[i].file),
                        refs.files[i].time.value_or(static_cast<double>(i))};
        if (const auto problem = notARegularFile(step.file)) {
            throw source.cannotRead("step " + std::to_string(i + 1) + " of " + std::to_string(n) +
                                    " (time " + formatNumber(step.time) + ") '" +
                                    refs.files[i].file + "': " + *problem);
        }
        steps.push_back(std::move(step));
    }
    std::stable_sort(steps.begin(), steps.end(),
                     [](const SeriesStep& a, const SeriesStep& b) { return a.time < b.time; });
    for (std::size_t i = 1; i < steps.size(); ++i) {
        if (steps[i].time == steps[i - 1].time) {
            throw source.cannotRead("two steps have the time " + formatNumber(steps[i].time) +
                                    " (a step in several parts is not supported)");
        }
    }
    return steps;
}

std::size_t selectSeriesStep(const std::vector<SeriesStep>& steps, const SeriesTime& time,
                             const std::string& path, const std::string& who) {
    const std::size_t n = steps.size();
    if (time.mode == SeriesTime::Mode::Index) {
        const double index = std::round(time.value);
        if (!(index >= 0.0 && index < static_cast<double>(n))) {
            throw FileSource{path, who}.fail(
                "time index " + formatNumber(time.value) + " is out of range (the series has " +
                std::to_string(n) + " steps, 0 to " + std::to_string(n - 1) + ")");
        }
        return static_cast<std::size_t>(index);
    }
    std::size_t chosen = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (steps[i].time <= time.value) {
            chosen = i;
        }
    }
    return chosen;
}

std::string sourceReadStamp(const std::string& path, const SeriesTime& time,
                            const std::string& who) {
    std::string file = path;
    if (lowerExtension(path) == ".pvd") {
        const auto steps = readPvdSeries(path, who);
        file = steps[selectSeriesStep(steps, time, path, who)].file;
    }
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    const auto written = std::filesystem::last_write_time(file, ec);
    return file + '\n' + std::to_string(size) + '\n' +
           std::to_string(written.time_since_epoch().count());
}

VtkDataset readVtkXmlDataset(const FileSource& source, const SeriesTime& time,
                             VtkMessageCapture& capture) {
    VtkDataset result;
    std::string file = source.path;
    std::string ext = lowerExtension(file);
    if (ext == ".pvd") {
        const auto steps = readPvdSeries(source.path, source.who);
        const std::size_t step = selectSeriesStep(steps, time, source.path, source.who);
        result.series = {steps.size(), step, steps[step].time, steps[step].file};
        file = steps[step].file;
        ext = lowerExtension(file);
        if (!formats().contains(ext)) {
            throw source.cannotRead("step " + std::to_string(step + 1) + " of " +
                                    std::to_string(steps.size()) + " '" + file +
                                    "': unsupported file type '" + ext + "'");
        }
    }
    const std::string label = result.series.steps > 0
                                  ? "step " + std::to_string(result.series.step + 1) + " of " +
                                        std::to_string(result.series.steps) + " '" + file + "': "
                                  : std::string();
    try {
        checkTree(file, ext, 0);
    } catch (const Error& e) {
        throw source.cannotRead(label + e.what());
    }
    capture.clear();
    vtkSmartPointer<vtkXMLReader> reader = formats().at(ext).reader();
    reader->SetFileName(file.c_str());
    reader->Update();
    if (!capture.errors().empty()) {
        throw source.cannotRead(label + capture.summary());
    }
    result.data = reader->GetOutputDataObject(0);
    if (!result.data) {
        throw source.cannotRead(label + "the reader produced no data");
    }
    try {
        checkCells(result.data);
    } catch (const Error& e) {
        throw source.cannotRead(label + e.what());
    }
    return result;
}

vtkSmartPointer<vtkImageData> readVtkXmlImageExtent(const FileSource& source,
                                                    VtkMessageCapture& capture,
                                                    std::array<int, 6>& whole,
                                                    const VoxelBox& box) {
    const std::string ext = lowerExtension(source.path);
    if (ext != ".vti" && ext != ".pvti")
        throw source.cannotRead("not VTK XML image data (.vti, .pvti)");
    try {
        checkTree(source.path, ext, 0);
    } catch (const Error& e) {
        throw source.cannotRead(e.what());
    }
    capture.clear();
    vtkSmartPointer<vtkXMLReader> reader = formats().at(ext).reader();
    reader->SetFileName(source.path.c_str());
    reader->UpdateInformation();
    if (!capture.errors().empty())
        throw source.cannotRead(capture.summary());
    vtkInformation* info = reader->GetOutputInformation(0);
    if (!info || !info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
        throw source.cannotRead("the file gives no whole extent");
    info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole.data());
    std::array<int, 6> extent{};
    for (int axis = 0; axis < 3; ++axis) {
        if (whole[2 * axis + 1] < whole[2 * axis])
            throw source.cannotRead("the file holds no voxels");
        const int lo = whole[2 * axis] + box.lo[axis], hi = whole[2 * axis] + box.hi[axis];
        if (lo > hi || lo < whole[2 * axis] || hi > whole[2 * axis + 1])
            throw source.fail("extent " + std::to_string(lo) + ".." + std::to_string(hi) +
                              " on axis " + std::to_string(axis) + " is outside the file's " +
                              std::to_string(whole[2 * axis]) + ".." +
                              std::to_string(whole[2 * axis + 1]));
        extent[2 * axis] = lo;
        extent[2 * axis + 1] = hi;
    }
    reader->UpdateExtent(extent.data());
    if (!capture.errors().empty())
        throw source.cannotRead(capture.summary());
    vtkSmartPointer<vtkImageData> image =
        vtkImageData::SafeDownCast(reader->GetOutputDataObject(0));
    if (!image)
        throw source.cannotRead("the reader produced no image");
    return image;
}

void checkDataFileType(const std::string& path, const std::vector<std::string>& extensions,
                       const std::string& who) {
    checkReadableFile(path, extensions, who);
    const FileSource source{path, who};
    const std::string ext = lowerExtension(path);
    if (ext == ".pvd") {
        const auto steps = readPvdSeries(path, who);
        for (std::size_t i = 0; i < steps.size(); ++i) {
            const std::string label = "step " + std::to_string(i + 1) + " of " +
                                      std::to_string(steps.size()) + " '" + steps[i].file + "': ";
            const std::string stepExt = lowerExtension(steps[i].file);
            if (!formats().contains(stepExt)) {
                throw source.cannotRead(label + "unsupported file type '" + stepExt + "'");
            }
            try {
                checkTree(steps[i].file, stepExt, 0);
            } catch (const Error& e) {
                throw source.cannotRead(label + e.what());
            }
        }
        return;
    }
    const auto xml = vtkXmlDatasetExtensions();
    if (std::find(xml.begin(), xml.end(), ext) != xml.end()) {
        try {
            checkTree(path, ext, 0);
        } catch (const Error& e) {
            throw source.cannotRead(e.what());
        }
    }
}

std::string describeDatasetArrays(vtkDataObject* data) {
    std::vector<std::string> points, cells;
    collectArrays(data, points, cells);
    return "point data: " + listOrNone(points) + "; cell data: " + listOrNone(cells);
}

}  // namespace strata
