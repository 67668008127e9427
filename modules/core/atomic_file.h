#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace strata {

// Writes `target` so that it is never seen half-written: `write` receives a temporary path in the
// same directory, and only when it returns normally is the file renamed over `target` (atomic on
// POSIX file systems). On an exception the temporary file is removed and the exception rethrown.
void writeFileAtomically(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path& temporary)>& write);

// Convenience for text and binary blobs.
void writeTextFileAtomically(const std::filesystem::path& target, const std::string& contents);

}  // namespace strata
