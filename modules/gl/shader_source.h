#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace strata::gl {

// Directories that root-relative shader paths ("util/ray.glsl") are resolved against, in search
// order: $STRATA_GLSL_DIR if set, Strata's own shaders (the source tree's glsl/ in the build
// tree, <prefix>/share/strata/glsl installed: core/install_paths.h), then every added directory.
class ShaderSearchPath {
public:
    // Appends a directory (ignored if already listed); throws Error if it is not a directory.
    static void addDirectory(const std::filesystem::path& directory);
    static std::vector<std::filesystem::path> directories();
    // Throws Error "shader 'x/y.comp' not found (searched: a, b)".
    static std::filesystem::path find(const std::string& rootRelative);
};

struct ShaderDefine {
    std::string name;
    std::string value;

    bool operator==(const ShaderDefine&) const = default;
};

struct ShaderSource {
    // Where one line of `text` came from. Lines made from C++ defines have file kDefines and
    // count the defines from 1.
    struct Origin {
        static constexpr std::uint32_t kDefines = 0xFFFFFFFFu;
        std::uint32_t file = 0;  // index into files
        std::uint32_t line = 0;  // 1-based line in that file
    };

    // Ready for glShaderSource: the entry file's #version line, the defines from C++, then the
    // code with the includes expanded.
    //
    // It has no '#line N file' directives. Mesa's GLSL parser reports most errors with source
    // string 0 whatever '#line' said (its YYLLOC_DEFAULT resets the number), so file numbers in
    // '#line' cannot tell files apart there; and drivers disagree on whether '#line N' numbers
    // the next line N or N + 1. Every driver counts the lines of the text it was given, so
    // mapLog() translates those through `lines` instead.
    std::string text;
    // files[0] is the entry file, then every included file, as root-relative paths.
    std::vector<std::string> files;
    // lines[k] is the origin of line k + 1 of text.
    std::vector<Origin> lines;

    // "glsl/util/ray.glsl" for file id 1, say.
    std::string displayName(std::size_t fileId) const;
    // "glsl/util/ray.glsl(42)" for a 1-based line of `text`; empty if out of range.
    std::string location(std::size_t textLine) const;
    // Rewrites driver log lines to 'glsl/abuffer/resolve.comp(42): error: ...'. Understands
    // Mesa ('0:42(12): error: ...'), NVIDIA ('0(42) : error C1234: ...') and the
    // 'ERROR: 0:42: ...' form of AMD and others; other lines pass through unchanged.
    std::string mapLog(const std::string& driverLog) const;
};

// Reads a shader entry file and resolves its includes.
//  - '#include "dir/file.glsl"' only, root-relative (no "..", not absolute); or '#include NAME'
//    where NAME is one of `defines` and its value is such a quoted path (a variant choosing a
//    file: the A-buffer layout's GLSL). Includes are expanded whatever #if they stand in, so a
//    computed include needs its define in every variant.
//  - Include-once: a file's second #include is dropped, so guards are optional and include
//    cycles end. The check is textual: including one file in two branches of an #if keeps only
//    the first.
//  - '#pragma once' is accepted and dropped; '#version' belongs to the entry file alone.
//  - Errors name the including file and line: "glsl/mesh/shade.frag(3): cannot include
//    'util/nope.glsl': not found (searched: ...)".
ShaderSource preprocessShader(const std::string& rootRelativePath,
                              const std::vector<ShaderDefine>& defines = {});

}  // namespace strata::gl
