#include "volume_writer.h"

#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkMatrix3x3.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnsignedShortArray.h>
#include <vtkXMLImageDataWriter.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "core/output_file.h"
#include "format_registry.h"
#include "io/vtk_messages.h"
#include "reader_support.h"

namespace strata {
namespace {

// Shortest text that reads back as the same double.
std::string exact(double v) {
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

std::string encodeVti(const Volume& volume, const std::string& path, const std::string& who) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(volume.dimensions.x, volume.dimensions.y, volume.dimensions.z);
    image->SetOrigin(volume.origin.x, volume.origin.y, volume.origin.z);
    image->SetSpacing(volume.spacing.x, volume.spacing.y, volume.spacing.z);
    double direction[9];
    for (int row = 0; row < 3; ++row) {
        for (int axis = 0; axis < 3; ++axis)
            direction[row * 3 + axis] = volume.orientation[axis][row];
    }
    image->SetDirectionMatrix(direction);
    vtkSmartPointer<vtkDataArray> array;
    switch (volume.format) {
        case VoxelFormat::Float32:
            array = vtkSmartPointer<vtkFloatArray>::New();
            break;
        case VoxelFormat::UInt8:
            array = vtkSmartPointer<vtkUnsignedCharArray>::New();
            break;
        case VoxelFormat::UInt16:
            array = vtkSmartPointer<vtkUnsignedShortArray>::New();
            break;
    }
    array->SetName(volume.fieldName.empty() ? "values" : volume.fieldName.c_str());
    array->SetNumberOfComponents(volume.components);
    array->SetNumberOfTuples(static_cast<vtkIdType>(volume.voxelCount()));
    std::memcpy(array->GetVoidPointer(0), volume.bytes.data(), volume.bytes.size());
    image->GetPointData()->SetScalars(array);

    VtkMessageCapture messages;
    auto writer = vtkSmartPointer<vtkXMLImageDataWriter>::New();
    writer->WriteToOutputStringOn();
    writer->SetInputData(image);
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

std::string encodeDx(const Volume& volume) {
    const glm::ivec3 d = volume.dimensions;
    std::string s;
    s += "# " + (volume.fieldName.empty() ? std::string("values") : volume.fieldName) +
         ", written by Strata's VolumeWriter\n";
    s += "object 1 class gridpositions counts " + std::to_string(d.x) + " " + std::to_string(d.y) +
         " " + std::to_string(d.z) + "\n";
    s += "origin " + exact(volume.origin.x) + " " + exact(volume.origin.y) + " " +
         exact(volume.origin.z) + "\n";
    for (int axis = 0; axis < 3; ++axis) {
        const glm::dvec3 delta = volume.orientation[axis] * volume.spacing[axis];
        s += "delta " + exact(delta.x) + " " + exact(delta.y) + " " + exact(delta.z) + "\n";
    }
    s += "object 2 class gridconnections counts " + std::to_string(d.x) + " " +
         std::to_string(d.y) + " " + std::to_string(d.z) + "\n";
    const int c = volume.components;
    s += "object 3 class array type float rank " + std::string(c == 1 ? "0" : "1") +
         (c == 1 ? "" : " shape " + std::to_string(c)) + " items " +
         std::to_string(volume.voxelCount()) + " data follows\n";
    // OpenDX's order: the last index fastest. float32 values need 9 significant digits.
    char text[32];
    int onLine = 0;
    for (int x = 0; x < d.x; ++x) {
        for (int y = 0; y < d.y; ++y) {
            for (int z = 0; z < d.z; ++z) {
                for (int k = 0; k < c; ++k) {
                    std::snprintf(text, sizeof text, "%.9g", volume.value(x, y, z, k));
                    s += text;
                    s += ++onLine == 3 ? '\n' : ' ';
                    onLine %= 3;
                }
            }
        }
    }
    if (onLine != 0)
        s += '\n';
    s += "attribute \"dep\" string \"positions\"\n";
    s += "object \"" + (volume.fieldName.empty() ? std::string("values") : volume.fieldName) +
         "\" class field\ncomponent \"positions\" value 1\ncomponent \"connections\" value 2\n"
         "component \"data\" value 3\n";
    return s;
}

std::string encodeNrrd(const Volume& volume) {
    const char* type = volume.format == VoxelFormat::Float32 ? "float"
                       : volume.format == VoxelFormat::UInt8 ? "uint8"
                                                             : "uint16";
    const glm::ivec3 d = volume.dimensions;
    const bool vector = volume.components > 1;
    std::string s = "NRRD0005\n# written by Strata's VolumeWriter\n";
    s += std::string("type: ") + type + "\n";
    s += std::string("dimension: ") + (vector ? "4" : "3") + "\n";
    s += "space dimension: 3\n";
    s += "sizes: " + (vector ? std::to_string(volume.components) + " " : std::string()) +
         std::to_string(d.x) + " " + std::to_string(d.y) + " " + std::to_string(d.z) + "\n";
    s += "space directions: " + std::string(vector ? "none " : "");
    for (int axis = 0; axis < 3; ++axis) {
        const glm::dvec3 delta = volume.orientation[axis] * volume.spacing[axis];
        s += "(" + exact(delta.x) + "," + exact(delta.y) + "," + exact(delta.z) + ")" +
             (axis < 2 ? " " : "\n");
    }
    if (vector)
        s += "kinds: vector space space space\n";
    s += "space origin: (" + exact(volume.origin.x) + "," + exact(volume.origin.y) + "," +
         exact(volume.origin.z) + ")\n";
    if (!volume.fieldName.empty())
        s += "content: " + volume.fieldName + "\n";
    if (volume.format != VoxelFormat::UInt8)
        s += "endian: little\n";
    s += "encoding: raw\n\n";
    // The bytes are already x fastest with components innermost, little-endian on every machine
    // Strata builds on.
    static_assert(std::endian::native == std::endian::little);
    s.append(reinterpret_cast<const char*>(volume.bytes.data()), volume.bytes.size());
    return s;
}

FormatRegistry<VolumeWriterFormatInfo>& registry() {
    // Never destroyed: modules may read it at exit. A built-in format is one entry here (or
    // VolumeWriterFormats::add from a module).
    static auto* instance = new FormatRegistry<VolumeWriterFormatInfo>(
        "volume writer format", "writer", "written",
        {{"VTI", {".vti"}, "VTK XML image data", encodeVti},
         {"OpenDX",
          {".dx"},
          "OpenDX, as APBS writes",
          [](const Volume& volume, const std::string&, const std::string&) {
              return encodeDx(volume);
          }},
         {"NRRD",
          {".nrrd"},
          "NRRD",
          [](const Volume& volume, const std::string&, const std::string&) {
              return encodeNrrd(volume);
          }}});
    return *instance;
}

}  // namespace

void VolumeWriterFormats::add(VolumeWriterFormatInfo info) {
    const bool hasEncoder = static_cast<bool>(info.encode);
    registry().add(std::move(info), hasEncoder);
}

std::vector<VolumeWriterFormatInfo> VolumeWriterFormats::all() {
    return registry().all();
}

std::vector<std::string> volumeWriterExtensions() {
    return registry().extensions();
}

std::string volumeWriterFormatsHelp() {
    return registry().help();
}

void writeVolume(const Volume& volume, const std::string& path, const std::string& who) {
    volume.validate(who);
    writeWithFormat(registry(), volume, path, who);
}

}  // namespace strata
