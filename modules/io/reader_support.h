#pragma once

#include <cstdint>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"

class vtkFieldData;

namespace strata {

// Shared checks of the VTK-based readers, so that volume and mesh readers fail alike.

// The file a reader is reading and who reads it, for messages "<who>: '<path>': <what>".
struct FileSource {
    const std::string& path;
    const std::string& who;

    Error fail(const std::string& what) const { return Error(who + ": '" + path + "': " + what); }
    Error cannotRead(const std::string& what) const { return fail("cannot read: " + what); }
};

// The extension in lower case, with its dot (".vtk"); empty when there is none.
std::string lowerExtension(const std::string& path);

// Throws Error "<who>: '<path>': unsupported file type '.x' (supported: .a, .b)",
// "<who>: '<path>': file not found" or "<who>: '<path>': not a regular file (a FIFO)".
void checkReadableFile(const std::string& path, const std::vector<std::string>& extensions,
                       const std::string& who);

// What `strata validate` checks of a data file without reading it, the same checks the readers
// make first: checkReadableFile, and for the VTK XML files of vtk_dataset_reader.h their
// <VTKFile type>, and the pieces, blocks and series steps they name (that each exists and has
// the right type and arrays), with the readers' messages.
void checkDataFileType(const std::string& path, const std::vector<std::string>& extensions,
                       const std::string& who);

// Every file a reader opens must be a regular file, checked before it is opened: a FIFO would
// block the read forever, /dev/zero would never end, and a folder fails deep inside the
// standard library. Returns nullopt for a regular file, else why not, without a prefix:
// "file not found", "not a regular file (a FIFO)" (a directory, a character device, a block
// device, a socket).
std::optional<std::string> notARegularFile(const std::string& path);

// Runs a reader's body and turns std::bad_alloc and std::length_error, which should never get
// this far (sizes are checked before allocating), into an Error that names the file:
// "<who>: '<path>': out of memory while reading the file (std::bad_alloc)".
template <typename Read>
auto guardAllocations(const std::string& path, const std::string& who, Read&& read) {
    try {
        return read();
    } catch (const std::bad_alloc&) {
        throw FileSource{path, who}.fail("out of memory while reading the file (std::bad_alloc)");
    } catch (const std::length_error& e) {
        throw FileSource{path, who}.fail(std::string("a size in the file is too large (") +
                                         e.what() + ")");
    }
}

// Inflates zlib or gzip data (the header is detected) into exactly `expected` bytes, which the
// caller has checked against the allocation limit. Throws Error "corrupt <kind> data (<zlib's
// reason>)" or "the <kind> data holds N bytes, expected M (the file is truncated)". Only where
// zlib was found at build time (STRATA_HAVE_ZLIB).
std::vector<std::uint8_t> inflateExactly(const std::uint8_t* data, std::size_t size,
                                         std::size_t expected, const std::string& kind);

// The names of the arrays in `data`, for "fields: a, b" lists; unnamed arrays show as
// "(unnamed)".
std::vector<std::string> arrayNames(vtkFieldData* data);

// "a, b" or "none".
std::string listOrNone(const std::vector<std::string>& names);

}  // namespace strata
