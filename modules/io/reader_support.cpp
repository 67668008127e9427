#include "reader_support.h"

#include <vtkFieldData.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/error.h"

namespace strata {

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

void checkReadableFile(const std::string& path, const std::vector<std::string>& extensions,
                       const std::string& who) {
    const std::string ext = lowerExtension(path);
    if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) {
        throw Error(who + ": '" + path + "': unsupported file type '" + ext +
                    "' (supported: " + joinList(extensions) + ")");
    }
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) {
        throw Error(who + ": '" + path + "': file not found");
    }
    if (!std::filesystem::is_regular_file(status)) {
        throw Error(who + ": '" + path + "': not a regular file");
    }
}

std::vector<std::string> arrayNames(vtkFieldData* data) {
    std::vector<std::string> names;
    if (!data) {
        return names;
    }
    for (int i = 0; i < data->GetNumberOfArrays(); ++i) {
        const char* name = data->GetArrayName(i);
        names.emplace_back(name && *name ? name : "(unnamed)");
    }
    return names;
}

std::string listOrNone(const std::vector<std::string>& names) {
    return names.empty() ? std::string("none") : joinList(names);
}

}  // namespace strata
