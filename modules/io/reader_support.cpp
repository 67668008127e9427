#include "reader_support.h"

#include <vtkFieldData.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/error.h"

#ifdef STRATA_HAVE_ZLIB
#include <zlib.h>
#endif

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
    if (const auto problem = notARegularFile(path)) {
        throw Error(who + ": '" + path + "': " + *problem);
    }
}

std::optional<std::string> notARegularFile(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (!fs::exists(status)) {
        return std::string("file not found");
    }
    if (fs::is_regular_file(status)) {
        return std::nullopt;
    }
    const char* kind = fs::is_directory(status)        ? "a directory"
                       : fs::is_fifo(status)           ? "a FIFO"
                       : fs::is_character_file(status) ? "a character device"
                       : fs::is_block_file(status)     ? "a block device"
                       : fs::is_socket(status)         ? "a socket"
                                                       : "not a file";
    return std::string("not a regular file (") + kind + ")";
}

#ifdef STRATA_HAVE_ZLIB
std::vector<std::uint8_t> inflateExactly(const std::uint8_t* data, std::size_t size,
                                         std::size_t expected, const std::string& kind) {
    // In pieces that fit zlib's 32-bit counters.
    constexpr std::size_t kPiece = std::size_t(1) << 30;
    std::vector<std::uint8_t> out(expected);
    z_stream z{};
    // 15 + 32: a gzip or a zlib header, detected from the data.
    if (inflateInit2(&z, 15 + 32) != Z_OK)
        throw Error("zlib failed to start");
    std::size_t consumed = 0, produced = 0;
    int status = Z_OK;
    while (produced < expected) {
        if (z.avail_in == 0 && consumed < size) {
            const std::size_t piece = std::min(size - consumed, kPiece);
            z.next_in = const_cast<Bytef*>(data + consumed);
            z.avail_in = static_cast<uInt>(piece);
            consumed += piece;
        }
        const std::size_t room = std::min(expected - produced, kPiece);
        z.next_out = out.data() + produced;
        z.avail_out = static_cast<uInt>(room);
        status = inflate(&z, Z_NO_FLUSH);
        produced += room - z.avail_out;
        if (status != Z_OK)
            break;
    }
    const std::string message = z.msg ? z.msg : "";
    inflateEnd(&z);
    if (status == Z_DATA_ERROR || status == Z_NEED_DICT || status == Z_MEM_ERROR) {
        throw Error("corrupt " + kind + " data (" +
                    (message.empty() ? std::string("zlib error") : message) + ")");
    }
    if (produced < expected) {
        throw Error("the " + kind + " data holds " + std::to_string(produced) +
                    " bytes, expected " + std::to_string(expected) + " (the file is truncated)");
    }
    return out;
}
#endif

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
