#pragma once

// The registry behind VolumeFormats, MeshFormats and the writers' formats: formats with a name,
// extensions (lower case, with the dot), a line of help and a function, registered once (the
// built-in ones when first asked, a plugin module's from its registration function) and looked
// up by extension. One piece of code, so every kind of format refuses a taken name or extension
// alike and lists its extensions and help alike.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/output_file.h"

namespace strata {

// `Info` has `name`, `extensions` and `help` members and the function the registry's user calls
// (the caller of add() says whether it is set).
template <typename Info>
class FormatRegistry {
public:
    // `kind` names the registry in messages ("volume format"), `role` the function ("reader",
    // "writer") and `verb` what a format does to its files ("read", "written").
    FormatRegistry(std::string kind, std::string role, std::string verb, std::vector<Info> builtIn)
        : kind_(std::move(kind)), role_(std::move(role)), verb_(std::move(verb)) {
        for (Info& info : builtIn)
            add(std::move(info), true);
    }

    // Throws Error when the name or an extension is taken, an extension lacks its dot, or the
    // format has no function; a refused format adds nothing.
    void add(Info info, bool hasFunction) {
        std::lock_guard lock(mutex_);
        if (info.name.empty() || info.extensions.empty() || !hasFunction)
            throw Error(kind_ + ": a format needs a name, extensions and a " + role_);
        for (std::string& ext : info.extensions) {
            ext = lowered(ext);
            if (ext.size() < 2 || ext[0] != '.' || ext.find('/') != std::string::npos) {
                throw Error(kind_ + " '" + info.name + "': extension '" + ext +
                            "' must start with a dot");
            }
        }
        for (const Info& format : formats_) {
            if (format.name == info.name)
                throw Error(kind_ + " '" + info.name + "' is registered already");
            for (const std::string& ext : info.extensions) {
                if (std::find(format.extensions.begin(), format.extensions.end(), ext) !=
                    format.extensions.end()) {
                    throw Error(kind_ + " '" + info.name + "': extension '" + ext + "' is " +
                                verb_ + " by '" + format.name + "' already");
                }
            }
        }
        formats_.push_back(std::move(info));
    }

    std::vector<Info> all() const {
        std::lock_guard lock(mutex_);
        return formats_;
    }

    // The format of an extension (with its dot, any case); none when no format has it.
    std::optional<Info> forExtension(const std::string& extension) const {
        const std::string ext = lowered(extension);
        std::lock_guard lock(mutex_);
        for (const Info& format : formats_) {
            if (std::find(format.extensions.begin(), format.extensions.end(), ext) !=
                format.extensions.end())
                return format;
        }
        return std::nullopt;
    }

    // Every format's extensions, in registration order.
    std::vector<std::string> extensions() const {
        std::lock_guard lock(mutex_);
        std::vector<std::string> out;
        for (const Info& format : formats_)
            out.insert(out.end(), format.extensions.begin(), format.extensions.end());
        return out;
    }

    // "VTK XML polydata (.vtp); STL (.stl)": every format's help and extensions, for help
    // texts.
    std::string help() const {
        std::string out;
        for (const Info& format : all()) {
            std::string exts;
            for (const std::string& ext : format.extensions)
                exts += (exts.empty() ? "" : ", ") + ext;
            out += (out.empty() ? "" : "; ") + format.help + " (" + exts + ")";
        }
        return out;
    }

    static std::string lowered(std::string text) {
        std::transform(text.begin(), text.end(), text.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        return text;
    }

private:
    std::string kind_;
    std::string role_;
    std::string verb_;
    mutable std::mutex mutex_;
    std::vector<Info> formats_;
};

// What writeVolume and writeVtkMesh do: encodes `data` with the writer format (an `encode`
// member) that the extension of `path` names and writes the file whole (writeOutputFile), or
// throws Error "<who>: cannot write '<path>': unsupported extension '.x' (supported: ...)".
template <class Info, class Data>
void writeWithFormat(const FormatRegistry<Info>& registry, const Data& data,
                     const std::string& path, const std::string& who) {
    const std::string extension =
        FormatRegistry<Info>::lowered(std::filesystem::path(path).extension().string());
    const auto format = registry.forExtension(extension);
    if (!format) {
        throw Error(who + ": cannot write '" + path + "': unsupported extension '" + extension +
                    "' (supported: " + joinList(registry.extensions()) + ")");
    }
    const std::string bytes = format->encode(data, path, who);
    try {
        writeOutputFile(path, bytes);
    } catch (const Error& e) {
        throw Error(who + ": " + e.what());
    }
}

}  // namespace strata
