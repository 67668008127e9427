#include "vtk_volume_reader.h"

#include <vtkBoundingBox.h>
#include <vtkCellData.h>
#include <vtkCharArray.h>
#include <vtkCompositeDataIterator.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataObjectTypes.h>
#include <vtkDataSet.h>
#include <vtkDataSetReader.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkMatrix3x3.h>
#include <vtkMetaImageReader.h>
#include <vtkNew.h>
#include <vtkPassArrays.h>
#include <vtkPointData.h>
#include <vtkResampleToImage.h>
#include <vtkSmartPointer.h>
#include <vtkStructuredPoints.h>
#include <vtkStructuredPointsReader.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnsignedShortArray.h>
#include <vtkXMLImageDataReader.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "core/limits.h"
#include "core/logging.h"
#include "core/strings.h"
#include "legacy_vtk_check.h"
#include "metaimage_header.h"
#include "reader_support.h"
#include "volume_reader.h"
#include "vtk_dataset_reader.h"
#include "vtk_messages.h"
#include "vtk_xml_check.h"

namespace strata {
namespace {

using Source = FileSource;

// Warnings that did not stop the read are passed on, not dropped.
void logWarnings(const Source& source, const VtkMessageCapture& capture) {
    for (const auto& warning : capture.warnings()) {
        Log::warn(source.who, "'" + source.path + "': " + warning);
    }
}

std::string describeValues(std::size_t count, const std::string& name, int components) {
    std::string text = std::to_string(count) + " values of '" + name + "'";
    if (components > 1) {
        text += " (" + std::to_string(components) + " components each)";
    }
    return text;
}

// vtkDataReader notices a short file only as a generic warning and leaves the rest of the array
// uninitialised. It reads arrays in file order and stops at the first short one, so the last
// point-data array is the one that was cut.
Error truncatedLegacyError(const Source& source, vtkImageData* image, std::size_t voxels) {
    vtkPointData* pd = image ? image->GetPointData() : nullptr;
    if (!pd || pd->GetNumberOfArrays() == 0) {
        return source.cannotRead("the file ends early");
    }
    const int last = pd->GetNumberOfArrays() - 1;
    const char* name = pd->GetArrayName(last);
    const int components = pd->GetAbstractArray(last)->GetNumberOfComponents();
    return source.cannotRead("expected " +
                             describeValues(voxels, name ? name : "(unnamed)", components) +
                             ", the file ends early");
}

std::size_t voxelsOf(vtkImageData* image) {
    int extent[6];
    image->GetExtent(extent);
    std::size_t n = 1;
    for (int axis = 0; axis < 3; ++axis) {
        const int d = extent[2 * axis + 1] - extent[2 * axis] + 1;
        n *= d > 0 ? static_cast<std::size_t>(d) : 0;
    }
    return n;
}

vtkSmartPointer<vtkImageData> readLegacy(const Source& source, VtkMessageCapture& capture) {
    vtkNew<vtkStructuredPointsReader> reader;
    reader->SetFileName(source.path.c_str());
    if (!reader->IsFileStructuredPoints()) {
        vtkNew<vtkDataSetReader> probe;
        probe->SetFileName(source.path.c_str());
        const int type = probe->ReadOutputType();
        if (type < 0) {
            throw source.cannotRead(
                "not a legacy VTK data file (it must start with '# vtk DataFile Version')");
        }
        throw source.cannotRead(std::string("the file holds a ") +
                                vtkDataObjectTypes::GetClassNameFromTypeId(type) +
                                ", not image data (DATASET STRUCTURED_POINTS)");
    }
    // VTK reads past a short array and trusts the header's sizes; the check reads the file
    // first (legacy_vtk_check.h).
    try {
        checkLegacyVtkFile(source.path);
    } catch (const Error& e) {
        throw source.cannotRead(e.what());
    }
    capture.clear();
    readLegacyFile(*reader);
    vtkSmartPointer<vtkImageData> image = reader->GetOutput();
    // A warning here is never harmless: it is how vtkDataReader reports a file that ends early.
    if (!capture.empty()) {
        if (capture.reportsTruncatedFile()) {
            throw truncatedLegacyError(source, image, image ? voxelsOf(image) : 0);
        }
        throw source.cannotRead(capture.summary());
    }
    return image;
}

vtkSmartPointer<vtkImageData> readXml(const Source& source, VtkMessageCapture& capture) {
    vtkNew<vtkXMLImageDataReader> reader;
    if (!reader->CanReadFile(source.path.c_str())) {
        throw source.cannotRead("not a VTK XML image data file (<VTKFile type=\"ImageData\">)");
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
    logWarnings(source, capture);
    return reader->GetOutput();
}

// metaio reports some problems only on std::cerr. Swapping the stream buffer is process-wide,
// hence the lock; Strata's own logging writes with stdio and is unaffected.
class ScopedCerrCapture {
public:
    ScopedCerrCapture() : lock_(mutex()), previous_(std::cerr.rdbuf(buffer_.rdbuf())) {}
    ~ScopedCerrCapture() { std::cerr.rdbuf(previous_); }
    ScopedCerrCapture(const ScopedCerrCapture&) = delete;
    ScopedCerrCapture& operator=(const ScopedCerrCapture&) = delete;

    // The captured lines joined by "; ".
    std::string text() const {
        std::istringstream lines(buffer_.str());
        std::string line, out;
        while (std::getline(lines, line)) {
            const auto begin = line.find_first_not_of(" \t\r");
            if (begin == std::string::npos) {
                continue;
            }
            if (!out.empty()) {
                out += "; ";
            }
            out += line.substr(begin);
        }
        return out;
    }

private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    std::lock_guard<std::mutex> lock_;
    std::ostringstream buffer_;
    std::streambuf* previous_;
};

vtkSmartPointer<vtkImageData> readMetaImage(const Source& source, VtkMessageCapture& capture,
                                            std::optional<glm::dmat3>& orientation) {
    MetaImageHeader header;
    try {
        header = parseMetaImageHeader(source.path);
        checkMetaImageData(source.path, header);
    } catch (const Error& e) {
        throw source.cannotRead(e.what());
    }
    orientation = header.orientation;
    capture.clear();
    vtkNew<vtkMetaImageReader> reader;
    reader->SetFileName(source.path.c_str());
    std::string metaioText;
    {
        ScopedCerrCapture cerrCapture;
        reader->Update();
        metaioText = cerrCapture.text();
    }
    if (!capture.errors().empty() || !metaioText.empty()) {
        std::string what = capture.summary();
        if (!metaioText.empty()) {
            what += (what.empty() ? "" : "; ") + metaioText;
        }
        throw source.cannotRead(what);
    }
    logWarnings(source, capture);
    vtkImageData* image = reader->GetOutput();
    if (header.compressedSizeFound) {
        // metaio inflated only the bytes CompressedDataSize claims: the voxels come from the
        // whole stream instead.
        vtkDataArray* scalars = image ? image->GetPointData()->GetScalars() : nullptr;
        if (!scalars)
            throw source.cannotRead("the reader produced no voxels");
        const auto bytes = static_cast<std::uint64_t>(scalars->GetNumberOfValues()) *
                           static_cast<std::uint64_t>(scalars->GetDataTypeSize());
        try {
            const std::vector<std::uint8_t> voxels = inflateMetaImageData(header, bytes);
            std::memcpy(scalars->GetVoidPointer(0), voxels.data(), voxels.size());
        } catch (const Error& e) {
            throw source.cannotRead(e.what());
        }
        scalars->Modified();
        Log::warn(source.who, "'" + source.path + "': CompressedDataSize = " +
                                  std::to_string(*header.compressedSize) +
                                  " is less than the zlib stream in '" + header.dataFile + "' (" +
                                  std::to_string(*header.compressedSizeFound) +
                                  " bytes); the whole stream was read");
    }
    return image;
}

// A grid's spacing, orientation and origin from VTK's image geometry: the origin is that of
// index 0, so an extent that does not start at 0 moves the first voxel away from it. The
// problem, when the spacing is not finite or 0 or the orientation is singular.
std::optional<std::string> setGridPlacement(Volume& volume, const double* spacing,
                                            const double* origin, const int* extent,
                                            const glm::dmat3& orientation) {
    for (int axis = 0; axis < 3; ++axis) {
        if (!std::isfinite(spacing[axis]) || spacing[axis] == 0.0) {
            std::ostringstream s;
            s << spacing[0] << " " << spacing[1] << " " << spacing[2];
            return "invalid spacing " + s.str();
        }
        volume.spacing[axis] = spacing[axis];
    }
    volume.orientation = orientation;
    const double det = glm::determinant(orientation);
    if (!std::isfinite(det) || std::abs(det) < 1e-12)
        return "the orientation matrix is singular";
    volume.origin = glm::dvec3(origin[0], origin[1], origin[2]) +
                    orientation * (glm::dvec3(extent[0], extent[2], extent[4]) * volume.spacing);
    return std::nullopt;
}

void copyVoxels(vtkDataArray* array, Volume& volume) {
    const std::size_t values = volume.voxelCount() * static_cast<std::size_t>(volume.components);
    auto copyAs = [&](VoxelFormat format, const void* data) {
        volume.format = format;
        volume.bytes.resize(values * voxelFormatBytes(format));
        std::memcpy(volume.bytes.data(), data, volume.bytes.size());
    };
    if (auto* f = vtkFloatArray::SafeDownCast(array)) {
        return copyAs(VoxelFormat::Float32, f->GetPointer(0));
    }
    if (auto* u8 = vtkUnsignedCharArray::SafeDownCast(array)) {
        return copyAs(VoxelFormat::UInt8, u8->GetPointer(0));
    }
    if (auto* u16 = vtkUnsignedShortArray::SafeDownCast(array)) {
        return copyAs(VoxelFormat::UInt16, u16->GetPointer(0));
    }
    // Double and the integer types Volume cannot hold (signed, 32 and 64 bit) become float32.
    // Doubles beyond float's range turn into +-Inf and are then counted as non-finite.
    volume.format = VoxelFormat::Float32;
    volume.bytes.resize(values * sizeof(float));
    float* out = reinterpret_cast<float*>(volume.bytes.data());
    const vtkIdType tuples = array->GetNumberOfTuples();
    const int components = array->GetNumberOfComponents();
    for (vtkIdType t = 0; t < tuples; ++t) {
        for (int c = 0; c < components; ++c) {
            *out++ = static_cast<float>(array->GetComponent(t, c));
        }
    }
}

std::shared_ptr<Volume> toVolume(const Source& source, vtkImageData* image,
                                 const std::string& field,
                                 const std::optional<glm::dmat3>& headerOrientation,
                                 bool warnNonFinite = true) {
    if (!image) {
        throw source.cannotRead("the reader produced no image");
    }
    int extent[6];
    image->GetExtent(extent);
    const glm::ivec3 dims(extent[1] - extent[0] + 1, extent[3] - extent[2] + 1,
                          extent[5] - extent[4] + 1);
    if (dims.x < 1 || dims.y < 1 || dims.z < 1) {
        throw source.cannotRead("the file holds no voxels");
    }

    vtkPointData* pd = image->GetPointData();
    const std::vector<std::string> fields = arrayNames(pd);
    if (fields.empty()) {
        const auto cellFields = arrayNames(image->GetCellData());
        throw source.cannotRead("the file has no point-data arrays" +
                                (cellFields.empty() ? std::string()
                                                    : " (only cell data: " + joinList(cellFields) +
                                                          "; volumes are sampled at the points)"));
    }
    vtkAbstractArray* abstract = nullptr;
    if (field.empty()) {
        abstract = pd->GetScalars() ? static_cast<vtkAbstractArray*>(pd->GetScalars())
                                    : pd->GetAbstractArray(0);
    } else {
        abstract = pd->GetAbstractArray(field.c_str());
        if (!abstract) {
            throw source.fail("field '" + field + "' not found (fields: " + joinList(fields) + ")");
        }
    }
    const std::string name =
        abstract->GetName() && *abstract->GetName() ? abstract->GetName() : "(unnamed)";
    auto* array = vtkDataArray::SafeDownCast(abstract);
    if (!array) {
        throw source.fail("field '" + name + "' holds " + abstract->GetClassName() +
                          " values, not numbers");
    }
    const int components = array->GetNumberOfComponents();
    if (components < 1 || components > 4) {
        throw source.fail("field '" + name + "' has " + std::to_string(components) +
                          " components (1 to 4 supported)");
    }
    auto volume = std::make_shared<Volume>();
    volume->dimensions = dims;
    volume->components = components;
    volume->fieldName = name;
    if (static_cast<std::size_t>(array->GetNumberOfTuples()) != volume->voxelCount()) {
        throw source.cannotRead("expected " +
                                describeValues(volume->voxelCount(), name, components) +
                                ", found " + std::to_string(array->GetNumberOfTuples()));
    }

    glm::dmat3 orientation(1.0);
    if (headerOrientation) {
        orientation = *headerOrientation;
    } else {
        const vtkMatrix3x3* direction = image->GetDirectionMatrix();
        for (int axis = 0; axis < 3; ++axis) {
            for (int row = 0; row < 3; ++row) {
                orientation[axis][row] = direction->GetElement(row, axis);
            }
        }
    }
    if (const auto problem =
            setGridPlacement(*volume, image->GetSpacing(), image->GetOrigin(), extent, orientation))
        throw source.cannotRead(*problem);

    SizeClaim claim;
    claim.times(static_cast<std::uint64_t>(dims.x))
        .times(static_cast<std::uint64_t>(dims.y))
        .times(static_cast<std::uint64_t>(dims.z), "voxels");
    if (components > 1) {
        claim.times(static_cast<std::uint64_t>(components), "components");
    }
    claim.times(4, "bytes");
    checkAllocation(claim, source);
    copyVoxels(array, *volume);
    volume->validate(source.who);
    volume->updateStatistics();
    if (volume->nonFiniteCount > 0 && warnNonFinite) {
        Log::warn(source.who, "'" + source.path + "': " + std::to_string(volume->nonFiniteCount) +
                                  " voxels are NaN or Inf; they are treated as empty");
    }
    return volume;
}

// The first array called `name` (empty: the active point scalars, else the first point array,
// else the first cell array) in the data set or the blocks of a multiblock.
struct FoundArray {
    vtkDataArray* array = nullptr;
    vtkAbstractArray* abstract = nullptr;
    bool cell = false;
};

void forEachDataSet(vtkDataObject* data, const std::function<void(vtkDataSet*)>& visit) {
    if (auto* set = vtkDataSet::SafeDownCast(data)) {
        visit(set);
    } else if (auto* composite = vtkCompositeDataSet::SafeDownCast(data)) {
        auto it = vtk::TakeSmartPointer(composite->NewIterator());
        for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem()) {
            forEachDataSet(it->GetCurrentDataObject(), visit);
        }
    }
}

FoundArray findArray(vtkDataObject* data, const std::string& field) {
    FoundArray found;
    auto take = [&](vtkAbstractArray* a, bool cell) {
        if (a && !found.abstract) {
            found.abstract = a;
            found.array = vtkDataArray::SafeDownCast(a);
            found.cell = cell;
        }
    };
    forEachDataSet(data, [&](vtkDataSet* set) {
        if (field.empty()) {
            take(set->GetPointData()->GetScalars(), false);
        } else {
            take(set->GetPointData()->GetAbstractArray(field.c_str()), false);
        }
    });
    if (!field.empty()) {
        forEachDataSet(data, [&](vtkDataSet* set) {
            take(set->GetCellData()->GetAbstractArray(field.c_str()), true);
        });
        return found;
    }
    forEachDataSet(data, [&](vtkDataSet* set) {
        if (set->GetPointData()->GetNumberOfArrays() > 0) {
            take(set->GetPointData()->GetAbstractArray(0), false);
        }
    });
    forEachDataSet(data, [&](vtkDataSet* set) {
        if (set->GetCellData()->GetNumberOfArrays() > 0) {
            take(set->GetCellData()->GetAbstractArray(0), true);
        }
    });
    return found;
}

std::string formatBounds(const double b[6]) {
    return "x " + formatNumber(b[0]) + " to " + formatNumber(b[1]) + ", y " + formatNumber(b[2]) +
           " to " + formatNumber(b[3]) + ", z " + formatNumber(b[4]) + " to " + formatNumber(b[5]);
}

std::shared_ptr<Volume> resampleToVolume(const Source& source, vtkDataObject* data,
                                         const std::string& field, glm::ivec3 resolution,
                                         VtkMessageCapture& capture) {
    const FoundArray found = findArray(data, field);
    if (!found.abstract) {
        if (field.empty()) {
            throw source.cannotRead("the file has no arrays to sample (" +
                                    describeDatasetArrays(data) + ")");
        }
        throw source.fail("field '" + field + "' not found (" + describeDatasetArrays(data) + ")");
    }
    const std::string name =
        found.abstract->GetName() && *found.abstract->GetName() ? found.abstract->GetName() : "";
    if (name.empty()) {
        throw source.cannotRead("the array to sample has no name");
    }
    if (!found.array) {
        throw source.fail("field '" + name + "' holds " + found.abstract->GetClassName() +
                          " values, not numbers");
    }
    const int components = found.array->GetNumberOfComponents();
    if (components < 1 || components > 4) {
        throw source.fail("field '" + name + "' has " + std::to_string(components) +
                          " components (1 to 4 supported)");
    }
    double bounds[6];
    vtkBoundingBox box;
    forEachDataSet(data, [&](vtkDataSet* set) {
        if (set->GetNumberOfPoints() > 0) {
            box.AddBounds(set->GetBounds());
        }
    });
    box.GetBounds(bounds);
    for (int axis = 0; axis < 3; ++axis) {
        if (!(bounds[2 * axis + 1] > bounds[2 * axis]) || !std::isfinite(bounds[2 * axis]) ||
            !std::isfinite(bounds[2 * axis + 1])) {
            throw source.cannotRead("the data spans no volume (bounds " + formatBounds(bounds) +
                                    "), so it cannot be resampled onto a grid");
        }
    }
    // The probe keeps every array of the input; only the one asked for travels.
    SizeClaim claim;
    claim.times(static_cast<std::uint64_t>(resolution.x))
        .times(static_cast<std::uint64_t>(resolution.y))
        .times(static_cast<std::uint64_t>(resolution.z), "samples");
    if (components > 1) {
        claim.times(static_cast<std::uint64_t>(components), "components");
    }
    claim.times(8, "bytes");
    checkAllocation(claim, source);

    vtkNew<vtkPassArrays> only;
    only->SetInputDataObject(data);
    only->AddArray(found.cell ? vtkDataObject::CELL : vtkDataObject::POINT, name.c_str());
    only->UseFieldTypesOn();
    only->AddFieldType(vtkDataObject::POINT);
    only->AddFieldType(vtkDataObject::CELL);

    // Cell values belong to cell centres: n samples at the centres of n equal cells over the
    // bounds. Point values belong to the corners: n samples from bound to bound.
    double sampling[6];
    for (int axis = 0; axis < 3; ++axis) {
        const double lo = bounds[2 * axis], hi = bounds[2 * axis + 1];
        const double half = found.cell ? 0.5 * (hi - lo) / resolution[axis] : 0.0;
        sampling[2 * axis] = lo + half;
        sampling[2 * axis + 1] = hi - half;
    }
    capture.clear();
    vtkNew<vtkResampleToImage> resample;
    resample->SetInputConnection(only->GetOutputPort());
    resample->UseInputBoundsOff();
    resample->SetSamplingBounds(sampling);
    resample->SetSamplingDimensions(resolution.x, resolution.y, resolution.z);
    resample->Update();
    if (!capture.errors().empty()) {
        throw source.cannotRead("resampling failed: " + capture.summary());
    }
    vtkImageData* probed = resample->GetOutput();
    vtkDataArray* values = probed ? probed->GetPointData()->GetArray(name.c_str()) : nullptr;
    auto* mask = probed ? vtkCharArray::SafeDownCast(
                              probed->GetPointData()->GetArray(resample->GetMaskArrayName()))
                        : nullptr;
    if (!values || !mask || values->GetNumberOfComponents() != components) {
        throw source.cannotRead("resampling produced no '" + name + "' values");
    }
    // Outside every cell the probe writes 0, which would read as data; NaN is empty.
    const vtkIdType samples = values->GetNumberOfTuples();
    vtkNew<vtkFloatArray> out;
    out->SetName(name.c_str());
    out->SetNumberOfComponents(components);
    out->SetNumberOfTuples(samples);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (vtkIdType t = 0; t < samples; ++t) {
        const bool inside = mask->GetValue(t) != 0;
        for (int c = 0; c < components; ++c) {
            out->SetComponent(t, c, inside ? values->GetComponent(t, c) : nan);
        }
    }
    vtkNew<vtkImageData> image;
    image->SetOrigin(probed->GetOrigin());
    image->SetSpacing(probed->GetSpacing());
    image->SetExtent(probed->GetExtent());
    image->GetPointData()->AddArray(out);
    return toVolume(source, image, name, std::nullopt, false);
}

std::shared_ptr<Volume> readVtkVolumeFile(const std::string& path, const std::string& field,
                                          const std::string& who);

}  // namespace

std::vector<std::string> vtkVolumeExtensions() {
    std::vector<std::string> extensions = {".vtk", ".vti", ".mha", ".mhd"};
    for (const auto& ext : vtkXmlDatasetExtensions()) {
        extensions.push_back(ext);
    }
    return extensions;
}

std::shared_ptr<Volume> readVtkVolume(const std::string& path, const VolumeReadOptions& options,
                                      const std::string& who, SeriesInfo* series) {
    checkReadableFile(path, vtkVolumeExtensions(), who);
    return guardAllocations(path, who, [&]() -> std::shared_ptr<Volume> {
        const std::string ext = lowerExtension(path);
        const auto xml = vtkXmlDatasetExtensions();
        if (std::find(xml.begin(), xml.end(), ext) == xml.end()) {
            return readVtkVolumeFile(path, options.field, who);
        }
        const Source source{path, who};
        VtkMessageCapture capture;
        const VtkDataset dataset = readVtkXmlDataset(source, options.time, capture);
        logWarnings(source, capture);
        if (series) {
            *series = dataset.series;
        }
        if (auto* image = vtkImageData::SafeDownCast(dataset.data)) {
            return toVolume(source, image, options.field, std::nullopt);
        }
        return resampleToVolume(source, dataset.data, options.field, options.resolution, capture);
    });
}

namespace {

// The stored type of a VTK scalar type id, where its size is fixed (VTK_LONG is not).
std::optional<RawScalar> rawScalarOf(int vtkType) {
    switch (vtkType) {
        case VTK_CHAR:
        case VTK_SIGNED_CHAR:
            return RawScalar::Int8;
        case VTK_UNSIGNED_CHAR:
            return RawScalar::UInt8;
        case VTK_SHORT:
            return RawScalar::Int16;
        case VTK_UNSIGNED_SHORT:
            return RawScalar::UInt16;
        case VTK_INT:
            return RawScalar::Int32;
        case VTK_UNSIGNED_INT:
            return RawScalar::UInt32;
        case VTK_LONG_LONG:
            return RawScalar::Int64;
        case VTK_UNSIGNED_LONG_LONG:
            return RawScalar::UInt64;
        case VTK_FLOAT:
            return RawScalar::Float;
        case VTK_DOUBLE:
            return RawScalar::Double;
        default:
            return std::nullopt;
    }
}

// MetaImage with uncompressed binary voxels in one file (LOCAL or named): the grid from the
// header, as vtkMetaImageReader reads it without its voxels (UpdateInformation), and a piece's
// rows read with seeks. Null for what the whole reader must read or refuse (compressed or text
// data, several data files, types of the platform's size, a header the checks refuse: the
// whole reader gives the message).
std::shared_ptr<Volume> readMetaImagePart(const Source& source, const VolumeReadOptions& options,
                                          const VoxelBox* box) {
    MetaImageHeader header;
    try {
        header = parseMetaImageHeader(source.path);
        checkMetaImageData(source.path, header);
    } catch (const Error&) {
        return nullptr;
    }
    if (header.compressed || !header.binary || header.dataFile == "LIST" ||
        header.elementType == "MET_LONG" || header.elementType == "MET_ULONG" ||
        !(options.field.empty() || options.field == "MetaImage"))
        return nullptr;
    VtkMessageCapture capture;
    vtkNew<vtkMetaImageReader> reader;
    reader->SetFileName(source.path.c_str());
    {
        ScopedCerrCapture cerrCapture;
        reader->UpdateInformation();
        if (!capture.errors().empty() || !cerrCapture.text().empty())
            return nullptr;
    }
    const auto type = rawScalarOf(reader->GetDataScalarType());
    const int* extent = reader->GetDataExtent();
    const double* spacing = reader->GetDataSpacing();
    const double* origin = reader->GetDataOrigin();
    const int components = reader->GetNumberOfScalarComponents();
    auto grid = std::make_shared<Volume>();
    grid->dimensions = {extent[1] - extent[0] + 1, extent[3] - extent[2] + 1,
                        extent[5] - extent[4] + 1};
    if (!type || components < 1 || components > 4 ||
        glm::any(glm::lessThan(grid->dimensions, glm::ivec3(1))))
        return nullptr;
    if (setGridPlacement(*grid, spacing, origin, extent,
                         header.orientation.value_or(glm::dmat3(1.0))))
        return nullptr;  // the whole reader says why
    grid->components = components;
    grid->format = rawScalarVoxelFormat(*type);
    grid->fieldName = "MetaImage";  // as vtkMetaImageReader names its one array
    if (!box)
        return grid;
    // Where the voxels start: after HeaderSize bytes, or (HeaderSize = -1) at the end of the
    // data file less the voxels, as metaio reads them.
    std::uint64_t start = header.dataOffset;
    if (header.headerSize == -1) {
        const std::uint64_t bytes =
            grid->voxelCount() * std::uint64_t(components) * rawScalarBytes(*type);
        std::error_code error;
        const std::uint64_t size = std::filesystem::file_size(header.dataPath, error);
        if (error || size < bytes)
            return nullptr;
        start = size - bytes;
    }
    const VolumeFileContext context{source.path, source.who};
    // Stored in the header's byte order; the host is little-endian (x86-64, arm64).
    return readRawPiece(*grid, header.dataPath, start, *type, header.bigEndian, *box, context);
}

}  // namespace

std::shared_ptr<Volume> readVtkVolumePart(const std::string& path, const VolumeReadOptions& options,
                                          const std::string& who, const VoxelBox* box) {
    const std::string ext = lowerExtension(path);
    const Source source{path, who};
    if (ext == ".mha" || ext == ".mhd")
        return readMetaImagePart(source, options, box);
    if (ext != ".vti" && ext != ".pvti")
        return nullptr;
    VtkMessageCapture capture;
    std::array<int, 6> whole{};
    auto read = [&](const VoxelBox& voxels, bool warn) {
        const auto image = readVtkXmlImageExtent(source, capture, whole, voxels);
        logWarnings(source, capture);
        return toVolume(source, image, options.field, std::nullopt, warn);
    };
    // The grid: the first voxel read as VTK reads it gives the type, the components, the field,
    // the spacing, the orientation and the origin (that of the whole extent's first voxel).
    auto grid = read(VoxelBox{glm::ivec3(0), glm::ivec3(0)}, false);
    grid->dimensions = {whole[1] - whole[0] + 1, whole[3] - whole[2] + 1, whole[5] - whole[4] + 1};
    grid->bytes.clear();
    grid->valueRange = {0.0, 0.0};
    grid->nonFiniteCount = 0;
    if (!box)
        return grid;
    auto piece = std::make_shared<Volume>(grid->pieceGrid(*box));
    const auto voxels = read(*box, true);
    if (voxels->dimensions != piece->dimensions || voxels->format != piece->format ||
        voxels->components != piece->components)
        throw source.cannotRead("the extent read is not the piece asked for");
    piece->bytes = voxels->bytes;
    piece->valueRange = voxels->valueRange;
    piece->nonFiniteCount = voxels->nonFiniteCount;
    return piece;
}

std::shared_ptr<Volume> readVtkVolume(const std::string& path, const std::string& field,
                                      const std::string& who) {
    VolumeReadOptions options;
    options.field = field;
    return readVtkVolume(path, options, who);
}

namespace {

std::shared_ptr<Volume> readVtkVolumeFile(const std::string& path, const std::string& field,
                                          const std::string& who) {
    const Source source{path, who};
    const std::string ext = lowerExtension(path);
    VtkMessageCapture capture;
    std::optional<glm::dmat3> headerOrientation;
    vtkSmartPointer<vtkImageData> image;
    if (ext == ".vtk") {
        image = readLegacy(source, capture);
    } else if (ext == ".vti") {
        image = readXml(source, capture);
    } else {
        image = readMetaImage(source, capture, headerOrientation);
    }
    return toVolume(source, image, field, headerOrientation);
}

}  // namespace

}  // namespace strata
