#include "vtk_messages.h"

#include <vtkDataReader.h>
#include <vtkLogger.h>
#include <vtkObject.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <mutex>
#include <regex>
#include <sstream>

#include "core/logging.h"

namespace strata {
namespace {

enum class Kind { Error, Warning, Other };

thread_local std::vector<VtkMessageCapture*> captureStack;

// VTK's messages read "ERROR: In ./IO/XML/vtkXMLReader.cxx, line 521\nvtkXMLImageDataReader
// (0x5564...): Error parsing input file.\n\n". The banner and the address mean nothing to a
// user and make messages differ from run to run.
std::string cleanText(const char* raw) {
    static const std::regex banner(R"(^(ERROR|Warning|Generic Warning|Debug): In .*, line \d+$)");
    static const std::regex objectPrefix(R"(^\w+ \(0x[0-9a-fA-F]+\): )");
    static const std::regex address(R"(\s*\(?0x[0-9a-fA-F]+\)?)");
    std::istringstream lines(raw ? raw : "");
    std::string line;
    std::string out;
    bool first = true;
    while (std::getline(lines, line)) {
        if (first && std::regex_match(line, banner)) {
            first = false;
            continue;
        }
        first = false;
        line = std::regex_replace(line, objectPrefix, "");
        line = std::regex_replace(line, address, "");
        const auto begin = line.find_first_not_of(" \t\r");
        if (begin == std::string::npos) {
            continue;
        }
        const auto end = line.find_last_not_of(" \t\r");
        if (!out.empty()) {
            out += ' ';
        }
        out += line.substr(begin, end - begin + 1);
    }
    return out;
}

// The executive's "Algorithm vtkXMLImageDataReader returned failure for request: <dump of a
// vtkInformation>" follows the reader's own, more specific error.
bool isPipelineBookkeeping(const std::string& text) {
    return text.rfind("Algorithm ", 0) == 0 &&
           (text.find("returned failure for request") != std::string::npos ||
            text.find("did not create output") != std::string::npos);
}

std::string shortenBookkeeping(const std::string& text) {
    const auto cut = text.find(" for request");
    return cut == std::string::npos ? text : text.substr(0, cut);
}

}  // namespace

class StrataVtkOutputWindow : public vtkOutputWindow {
public:
    static StrataVtkOutputWindow* New();
    vtkTypeMacro(StrataVtkOutputWindow, vtkOutputWindow)

        void DisplayText(const char* text) override {
        deliver(Kind::Other, text);
    }
    void DisplayErrorText(const char* text) override { deliver(Kind::Error, text); }
    void DisplayWarningText(const char* text) override { deliver(Kind::Warning, text); }
    void DisplayGenericWarningText(const char* text) override { deliver(Kind::Warning, text); }
    void DisplayDebugText(const char* text) override { Log::debug("vtk", cleanText(text)); }

private:
    static void deliver(Kind kind, const char* raw) {
        std::string text = cleanText(raw);
        if (text.empty()) {
            return;
        }
        if (!captureStack.empty()) {
            VtkMessageCapture* capture = captureStack.back();
            (kind == Kind::Error ? capture->errors_ : capture->warnings_)
                .push_back(std::move(text));
            return;
        }
        switch (kind) {
            case Kind::Error:
                Log::error("vtk", text);
                break;
            case Kind::Warning:
                Log::warn("vtk", text);
                break;
            case Kind::Other:
                Log::info("vtk", text);
                break;
        }
    }
};

vtkStandardNewMacro(StrataVtkOutputWindow);

void VtkMessageCapture::install() {
    static std::once_flag once;
    std::call_once(once, [] {
        vtkOutputWindow::SetInstance(vtkSmartPointer<StrataVtkOutputWindow>::New());
        // vtkLogger prints every error and warning to stderr on its own, before the output
        // window sees it.
        vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
    });
}

VtkMessageCapture::VtkMessageCapture() {
    install();
    // With the global display off VTK drops its messages before they reach the output window,
    // and a truncated legacy file would pass unnoticed. The display is never left off: the
    // output window already keeps VTK quiet.
    vtkObject::GlobalWarningDisplayOn();
    captureStack.push_back(this);
}

VtkMessageCapture::~VtkMessageCapture() {
    const auto it = std::find(captureStack.rbegin(), captureStack.rend(), this);
    if (it != captureStack.rend()) {
        captureStack.erase(std::next(it).base());
    }
}

bool VtkMessageCapture::contains(const std::string& fragment) const {
    auto has = [&](const std::string& m) { return m.find(fragment) != std::string::npos; };
    return std::any_of(errors_.begin(), errors_.end(), has) ||
           std::any_of(warnings_.begin(), warnings_.end(), has);
}

void VtkMessageCapture::clear() {
    errors_.clear();
    warnings_.clear();
}

std::string VtkMessageCapture::summary() const {
    constexpr std::size_t kMaxShown = 3;
    std::vector<std::string> all(errors_);
    all.insert(all.end(), warnings_.begin(), warnings_.end());
    std::vector<std::string> distinct;
    for (const auto& m : all) {
        if (!isPipelineBookkeeping(m) &&
            std::find(distinct.begin(), distinct.end(), m) == distinct.end()) {
            distinct.push_back(m);
        }
    }
    if (distinct.empty() && !all.empty()) {
        distinct.push_back(shortenBookkeeping(all.front()));
    }
    std::string out;
    for (std::size_t i = 0; i < distinct.size() && i < kMaxShown; ++i) {
        if (!out.empty()) {
            out += "; ";
        }
        out += distinct[i];
    }
    if (distinct.size() > kMaxShown) {
        out += " (and " + std::to_string(distinct.size() - kMaxShown) + " more)";
    }
    return out;
}

bool VtkMessageCapture::reportsTruncatedFile() const {
    return contains("Error reading binary data") || contains("Error reading ascii data");
}

void readLegacyFile(vtkDataReader& reader) {
    reader.ReadAllScalarsOn();
    reader.ReadAllVectorsOn();
    reader.ReadAllNormalsOn();
    reader.ReadAllTensorsOn();
    reader.ReadAllColorScalarsOn();
    reader.ReadAllTCoordsOn();
    reader.ReadAllFieldsOn();
    reader.Update();
}

}  // namespace strata
