#include "gl/shader_source.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/install_paths.h"

namespace strata::gl {

namespace fs = std::filesystem;

namespace {

std::mutex gSearchPathMutex;
std::vector<fs::path> gAddedDirectories;

fs::path normalised(const fs::path& directory) {
    std::error_code error;
    fs::path out = fs::weakly_canonical(directory, error);
    return error ? directory.lexically_normal() : out;
}

// Empty if `path` is a usable root-relative shader path, else the reason it is not.
std::string rootRelativeProblem(const std::string& path) {
    if (path.empty())
        return "empty path";
    if (path.find('\\') != std::string::npos)
        return "use '/' as separator";
    const fs::path p(path);
    if (p.is_absolute() || path.front() == '/')
        return "must be relative to a glsl/ root";
    for (const auto& part : p)
        if (part == "..")
            return "'..' is not allowed, paths are relative to a glsl/ root";
    return "";
}

std::string searchedList(const std::vector<fs::path>& directories) {
    std::vector<std::string> names;
    for (const auto& directory : directories)
        names.push_back(directory.string());
    return names.empty() ? std::string("no directories") : joinList(names);
}

// The first directory holding the file wins; an empty path means none does.
fs::path findIn(const std::vector<fs::path>& directories, const std::string& rootRelative) {
    for (const auto& directory : directories) {
        fs::path candidate = directory / rootRelative;
        std::error_code error;
        if (fs::is_regular_file(candidate, error))
            return candidate;
    }
    return {};
}

std::vector<std::string> readLines(const fs::path& file, const std::string& who) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw Error(who + ": cannot read '" + file.string() + "'");
    std::vector<std::string> lines;
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        lines.push_back(std::move(line));
    }
    if (in.bad())
        throw Error(who + ": cannot read '" + file.string() + "'");
    return lines;
}

bool isIdentifierChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}

bool isIdentifier(const std::string& name) {
    if (name.empty() || std::isdigit(static_cast<unsigned char>(name.front())) != 0)
        return false;
    return std::all_of(name.begin(), name.end(), isIdentifierChar);
}

std::size_t skipSpace(const std::string& text, std::size_t at) {
    while (at < text.size() && (text[at] == ' ' || text[at] == '\t'))
        ++at;
    return at;
}

// Follows /* */ comments across lines. Returns whether the line has anything besides comments
// and white space; `inBlock` carries the comment state to the next line.
bool scanLine(const std::string& line, bool& inBlock) {
    bool code = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        if (inBlock) {
            if (line[i] == '*' && i + 1 < line.size() && line[i + 1] == '/') {
                inBlock = false;
                ++i;
            }
        } else if (line[i] == '/' && i + 1 < line.size() && line[i + 1] == '/') {
            break;
        } else if (line[i] == '/' && i + 1 < line.size() && line[i + 1] == '*') {
            inBlock = true;
            ++i;
        } else if (line[i] != ' ' && line[i] != '\t') {
            code = true;
        }
    }
    return code;
}

// A preprocessor directive: the name after '#' and where its arguments start.
struct Directive {
    std::string name;
    std::size_t argumentsAt = 0;
};

bool parseDirective(const std::string& line, Directive& directive) {
    std::size_t at = skipSpace(line, 0);
    if (at >= line.size() || line[at] != '#')
        return false;
    at = skipSpace(line, at + 1);
    const std::size_t nameStart = at;
    while (at < line.size() && isIdentifierChar(line[at]))
        ++at;
    directive.name = line.substr(nameStart, at - nameStart);
    directive.argumentsAt = at;
    return true;
}

// '"path"' followed by nothing but white space or a comment.
bool parseIncludeArgument(const std::string& line, std::size_t at, std::string& path) {
    at = skipSpace(line, at);
    if (at >= line.size() || line[at] != '"')
        return false;
    const std::size_t close = line.find('"', at + 1);
    if (close == std::string::npos)
        return false;
    path = line.substr(at + 1, close - at - 1);
    const std::size_t rest = skipSpace(line, close + 1);
    return rest == line.size() || line.compare(rest, 2, "//") == 0 ||
           line.compare(rest, 2, "/*") == 0;
}

class Preprocessor {
public:
    Preprocessor(ShaderSource& source, std::vector<fs::path> directories)
        : source_(source), directories_(std::move(directories)) {}

    void run(const std::string& entryPath, const std::vector<ShaderDefine>& defines) {
        const fs::path entryFile = findIn(directories_, entryPath);
        if (entryFile.empty()) {
            throw Error("shader '" + entryPath +
                        "' not found (searched: " + searchedList(directories_) + ")");
        }
        source_.files.push_back(fs::path(entryPath).lexically_normal().generic_string());
        included_.insert(normalised(entryFile));
        const std::string who = "shader '" + entryPath + "'";
        const std::vector<std::string> lines = readLines(entryFile, who);

        // GLSL allows only comments and white space before #version.
        bool inBlock = false;
        std::size_t versionIndex = lines.size();
        for (std::size_t i = 0; i < lines.size(); ++i) {
            const bool startsInComment = inBlock;
            if (!scanLine(lines[i], inBlock))
                continue;
            Directive directive;
            if (startsInComment || !parseDirective(lines[i], directive) ||
                directive.name != "version") {
                throw Error(location(0, i + 1) + ": expected #version before anything else");
            }
            versionIndex = i;
            break;
        }
        if (versionIndex == lines.size())
            throw Error(who + ": no #version line");

        emit(lines[versionIndex], 0, versionIndex + 1);
        std::set<std::string> names;
        std::uint32_t defineIndex = 0;
        for (const ShaderDefine& define : defines) {
            if (!isIdentifier(define.name) || define.name.rfind("GL_", 0) == 0) {
                throw Error(who + ": define name '" + define.name + "' is not a usable identifier");
            }
            if (!names.insert(define.name).second)
                throw Error(who + ": define '" + define.name + "' given twice");
            if (define.value.find_first_of("\r\n") != std::string::npos) {
                throw Error(who + ": define '" + define.name + "' has a line break in its value");
            }
            emit("#define " + define.name + (define.value.empty() ? "" : " " + define.value),
                 ShaderSource::Origin::kDefines, ++defineIndex);
            defines_[define.name] = define.value;
        }
        emitLines(0, lines, versionIndex + 1, inBlock);
        source_.text = out_.str();
    }

private:
    // '#include NAME', NAME a define from C++ whose value is '"dir/file.glsl"': how a variant
    // picks a file (the A-buffer layout's storage and gather, STRATA_LAYOUT_FILE). Only the
    // defines from C++ count, never a #define in the shader text, so what gets included is
    // decided where the variant is chosen. An identifier that is no such define is an error.
    bool parseComputedInclude(const std::string& line, std::size_t at, std::size_t fileId,
                              std::size_t lineNumber, std::string& path) const {
        at = skipSpace(line, at);
        std::size_t end = at;
        while (end < line.size() && isIdentifierChar(line[end]))
            ++end;
        const std::string name = line.substr(at, end - at);
        if (name.empty() || !isIdentifier(name))
            return false;
        const std::size_t rest = skipSpace(line, end);
        if (rest != line.size() && line.compare(rest, 2, "//") != 0 &&
            line.compare(rest, 2, "/*") != 0) {
            return false;
        }
        const auto found = defines_.find(name);
        if (found == defines_.end()) {
            throw Error(location(fileId, lineNumber) + ": #include " + name + ": no define '" +
                        name + "' was given from C++");
        }
        if (!parseIncludeArgument(found->second, 0, path)) {
            throw Error(location(fileId, lineNumber) + ": #include " + name + ": its value " +
                        found->second + " is not a quoted path \"dir/file.glsl\"");
        }
        return true;
    }

    std::string location(std::size_t fileId, std::size_t line) const {
        return source_.displayName(fileId) + "(" + std::to_string(line) + ")";
    }

    // Emits lines[first..] of file `fileId`, expanding includes.
    void emitLines(std::size_t fileId, const std::vector<std::string>& lines, std::size_t first,
                   bool inBlock) {
        for (std::size_t i = first; i < lines.size(); ++i) {
            const std::string& line = lines[i];
            const std::size_t lineNumber = i + 1;
            const bool startsInComment = inBlock;
            scanLine(line, inBlock);
            Directive directive;
            if (startsInComment || !parseDirective(line, directive)) {
                emit(line, fileId, lineNumber);
                continue;
            }
            if (directive.name == "include") {
                std::string path;
                if (!parseIncludeArgument(line, directive.argumentsAt, path) &&
                    !parseComputedInclude(line, directive.argumentsAt, fileId, lineNumber, path)) {
                    throw Error(location(fileId, lineNumber) +
                                ": malformed #include, expected #include \"dir/file.glsl\" "
                                "(relative to a glsl/ root) or #include NAME of a define from "
                                "C++ whose value is such a path");
                }
                include(fileId, lineNumber, path);
            } else if (directive.name == "version") {
                throw Error(location(fileId, lineNumber) +
                            (fileId == 0 ? ": #version given twice"
                                         : ": #version belongs in the entry shader only"));
            } else if (directive.name == "pragma" &&
                       line.compare(skipSpace(line, directive.argumentsAt), 4, "once") == 0) {
                // Every file is included once anyway.
            } else {
                emit(line, fileId, lineNumber);
            }
        }
        // An open comment would swallow the code after the #include.
        if (inBlock && fileId != 0)
            throw Error(source_.displayName(fileId) + ": unterminated /* comment at end of file");
    }

    void include(std::size_t fileId, std::size_t lineNumber, const std::string& path) {
        const std::string where = location(fileId, lineNumber) + ": cannot include '" + path + "'";
        if (const std::string problem = rootRelativeProblem(path); !problem.empty())
            throw Error(where + ": " + problem);
        const fs::path file = findIn(directories_, path);
        if (file.empty())
            throw Error(where + ": not found (searched: " + searchedList(directories_) + ")");
        if (!included_.insert(normalised(file)).second)
            return;
        const std::vector<std::string> lines = readLines(file, where);
        const std::size_t childId = source_.files.size();
        source_.files.push_back(fs::path(path).lexically_normal().generic_string());
        emitLines(childId, lines, 0, false);
    }

    void emit(const std::string& line, std::size_t fileId, std::size_t lineNumber) {
        out_ << line << '\n';
        source_.lines.push_back(
            {static_cast<std::uint32_t>(fileId), static_cast<std::uint32_t>(lineNumber)});
    }

    ShaderSource& source_;
    std::vector<fs::path> directories_;
    std::set<fs::path> included_;
    std::map<std::string, std::string> defines_;  // from C++, for '#include NAME'
    std::ostringstream out_;
};

bool parseNumber(const std::string& text, std::size_t& at, std::size_t& value) {
    const std::size_t start = at;
    value = 0;
    while (at < text.size() && std::isdigit(static_cast<unsigned char>(text[at])) != 0) {
        value = value * 10 + static_cast<std::size_t>(text[at] - '0');
        ++at;
    }
    return at > start;
}

bool consume(const std::string& text, std::size_t& at, const char* expected) {
    const std::size_t length = std::char_traits<char>::length(expected);
    if (text.compare(at, length, expected) != 0)
        return false;
    at += length;
    return true;
}

}  // namespace

void ShaderSearchPath::addDirectory(const fs::path& directory) {
    std::error_code error;
    if (!fs::is_directory(directory, error))
        throw Error("ShaderSearchPath: '" + directory.string() + "' is not a directory");
    const fs::path entry = normalised(directory);
    std::lock_guard lock(gSearchPathMutex);
    if (std::find(gAddedDirectories.begin(), gAddedDirectories.end(), entry) ==
        gAddedDirectories.end())
        gAddedDirectories.push_back(entry);
}

std::vector<fs::path> ShaderSearchPath::directories() {
    std::vector<fs::path> out;
    auto add = [&](const fs::path& directory) {
        const fs::path entry = normalised(directory);
        if (std::find(out.begin(), out.end(), entry) == out.end())
            out.push_back(entry);
    };
    // Read on every call so that a test or a user can point at another folder at run time.
    if (const char* env = std::getenv("STRATA_GLSL_DIR"); env && *env)
        add(env);
    add(strataPaths().glsl);
    std::lock_guard lock(gSearchPathMutex);
    for (const auto& directory : gAddedDirectories)
        add(directory);
    return out;
}

fs::path ShaderSearchPath::find(const std::string& rootRelative) {
    if (const std::string problem = rootRelativeProblem(rootRelative); !problem.empty())
        throw Error("shader '" + rootRelative + "': " + problem);
    const std::vector<fs::path> searched = directories();
    fs::path file = findIn(searched, rootRelative);
    if (file.empty()) {
        throw Error("shader '" + rootRelative + "' not found (searched: " + searchedList(searched) +
                    ")");
    }
    return file;
}

std::string ShaderSource::displayName(std::size_t fileId) const {
    if (fileId == Origin::kDefines)
        return "<defines from C++>";
    return fileId < files.size() ? "glsl/" + files[fileId] : "source " + std::to_string(fileId);
}

std::string ShaderSource::location(std::size_t textLine) const {
    if (textLine == 0 || textLine > lines.size())
        return "";
    const Origin& origin = lines[textLine - 1];
    return displayName(origin.file) + "(" + std::to_string(origin.line) + ")";
}

std::string ShaderSource::mapLog(const std::string& driverLog) const {
    std::string out;
    std::size_t lineStart = 0;
    while (lineStart < driverLog.size()) {
        std::size_t lineEnd = driverLog.find('\n', lineStart);
        const bool hasNewline = lineEnd != std::string::npos;
        if (!hasNewline)
            lineEnd = driverLog.size();
        const std::string line = driverLog.substr(lineStart, lineEnd - lineStart);
        lineStart = lineEnd + 1;

        // Source string 0 is the only one there is: `text` is passed as one string.
        std::size_t sourceId = 1, textLine = 0, column = 0, at = 0;
        std::string rest;
        if (parseNumber(line, at, sourceId)) {
            const std::size_t afterId = at;
            if (consume(line, at, ":") && parseNumber(line, at, textLine) &&
                consume(line, at, "(") && parseNumber(line, at, column) &&
                consume(line, at, "): ")) {
                rest = line.substr(at);  // Mesa: '0:42(12): error: ...'
            } else if (at = afterId; consume(line, at, "(") && parseNumber(line, at, textLine) &&
                                     consume(line, at, ") : ")) {
                rest = line.substr(at);  // NVIDIA: '0(42) : error C1234: ...'
            }
        } else {
            // AMD, Intel on Windows, Apple: 'ERROR: 0:42: ...'
            for (const char* severity : {"ERROR", "WARNING"}) {
                at = 0;
                if (consume(line, at, severity) && consume(line, at, ": ") &&
                    parseNumber(line, at, sourceId) && consume(line, at, ":") &&
                    parseNumber(line, at, textLine) && consume(line, at, ":")) {
                    std::string lower = severity;
                    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) {
                        return static_cast<char>(std::tolower(c));
                    });
                    rest = lower + ": " + line.substr(skipSpace(line, at));
                    break;
                }
            }
        }
        const std::string where = sourceId == 0 ? location(textLine) : "";
        out += where.empty() || rest.empty() ? line : where + ": " + rest;
        if (hasNewline)
            out += '\n';
    }
    return out;
}

ShaderSource preprocessShader(const std::string& rootRelativePath,
                              const std::vector<ShaderDefine>& defines) {
    if (const std::string problem = rootRelativeProblem(rootRelativePath); !problem.empty())
        throw Error("shader '" + rootRelativePath + "': " + problem);
    ShaderSource source;
    Preprocessor(source, ShaderSearchPath::directories()).run(rootRelativePath, defines);
    return source;
}

}  // namespace strata::gl
