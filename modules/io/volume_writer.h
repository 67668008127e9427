#pragma once

#include <functional>
#include <string>
#include <vector>

#include "data/volume.h"

namespace strata {

// Writes a volume so that ParaView, APBS's tools or any NRRD reader can check it, and so that
// VolumeSource reads back exactly the same samples, origin, spacing and orientation:
//   .vti   VTK XML image data (binary, zlib), the voxel format kept, orientation as Direction
//   .dx    OpenDX text grid as APBS writes it (origin, three deltas = orientation * spacing,
//          values with 9 significant digits, z fastest); scalars and vectors, read back as
//          float32 (exact for float32, uint8 and uint16 values)
//   .nrrd  NRRD 0005, raw little-endian data, the voxel format kept, space directions and
//          space origin
// Encoded in memory and written by writeOutputFile (whole or not at all). Errors: "<who>:
// cannot write 'x.vti': ...".
// The format is the writer format its extension names (VolumeWriterFormats).
void writeVolume(const Volume& volume, const std::string& path,
                 const std::string& who = "VolumeWriter");

// A volume file format writeVolume writes: its name, extensions, a line of help and the encoder,
// which returns the whole file's bytes (writeVolume writes them with writeOutputFile) or throws
// Error "<who>: cannot write '<path>': <what>".
struct VolumeWriterFormatInfo {
    std::string name;
    std::vector<std::string> extensions;
    std::string help;
    std::function<std::string(const Volume& volume, const std::string& path,
                              const std::string& who)>
        encode;
};

// The registry of volume writer formats (.vti, .dx, .nrrd built in), as VolumeFormats is for
// reading; a plugin module may add one. VolumeWriter's help texts come from it.
class VolumeWriterFormats {
public:
    // Throws Error when the name or an extension is taken, or the format has no encoder.
    static void add(VolumeWriterFormatInfo info);
    static std::vector<VolumeWriterFormatInfo> all();
};

std::vector<std::string> volumeWriterExtensions();
// "VTK XML image data (.vti); ...", for help texts.
std::string volumeWriterFormatsHelp();

}  // namespace strata
