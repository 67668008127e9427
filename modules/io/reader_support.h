#pragma once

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

// Throws Error "<who>: '<path>': unsupported file type '.x' (supported: .a, .b)" or
// "<who>: '<path>': file not found".
void checkReadableFile(const std::string& path, const std::vector<std::string>& extensions,
                       const std::string& who);

// The names of the arrays in `data`, for "fields: a, b" lists; unnamed arrays show as
// "(unnamed)".
std::vector<std::string> arrayNames(vtkFieldData* data);

// "a, b" or "none".
std::string listOrNone(const std::vector<std::string>& names);

}  // namespace strata
