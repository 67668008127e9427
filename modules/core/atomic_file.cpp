#include "atomic_file.h"

#include <fstream>
#include <random>

#include "error.h"

namespace strata {

void writeFileAtomically(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path&)>& write) {
    namespace fs = std::filesystem;
    const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        throw Error("cannot write '" + target.string() + "': directory '" + dir.string() +
                    "' does not exist");
    }
    // The temporary keeps the target's extension: some writers (OpenImageIO) pick the format
    // from it.
    std::random_device random;
    const fs::path temporary =
        dir / ("." + target.stem().string() + ".tmp" + std::to_string(random() % 1000000) +
               target.extension().string());
    try {
        write(temporary);
        fs::rename(temporary, target);
    } catch (const fs::filesystem_error& e) {
        fs::remove(temporary, ec);
        throw Error("cannot write '" + target.string() + "': " + e.code().message());
    } catch (...) {
        fs::remove(temporary, ec);
        throw;
    }
}

void writeTextFileAtomically(const std::filesystem::path& target, const std::string& contents) {
    writeFileAtomically(target, [&](const std::filesystem::path& temporary) {
        std::ofstream out(temporary, std::ios::binary);
        out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
        out.close();
        if (!out) throw Error("cannot write '" + target.string() + "': write failed");
    });
}

}  // namespace strata
