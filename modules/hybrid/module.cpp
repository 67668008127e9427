#include "module.h"

#include <system_error>

#include "core/error.h"
#include "gl/shader_source.h"

namespace strata {

ModuleContext::ModuleContext(std::string name, std::filesystem::path file,
                             ProcessorFactory& processors)
    : name_(std::move(name)), file_(std::move(file)), processors_(processors) {}

void ModuleContext::registerProcessor(const ProcessorInfo& info,
                                      ProcessorFactory::Creator creator) {
    processors_.registerProcessor(info, std::move(creator), name_);
}

void ModuleContext::addShaderDirectory(const std::filesystem::path& folder) {
    const std::filesystem::path directory =
        folder.is_absolute() ? folder : this->directory() / folder;
    std::error_code ec;
    if (!std::filesystem::is_directory(directory, ec)) {
        throw Error("module '" + name_ + "': shader folder '" + directory.string() +
                    "' is not a folder");
    }
    gl::ShaderSearchPath::addDirectory(directory);
}

}  // namespace strata
