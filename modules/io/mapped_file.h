#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace strata {

// A regular file mapped read-only into memory, for the checks that walk a whole file before VTK
// reads it (legacy_vtk_check, vtk_xml_check): the bytes cost address space, not an allocation.
// Throws Error("<what>") without a prefix: "file not found", "not a regular file (a FIFO)",
// "cannot open the file".
class MappedFile {
public:
    explicit MappedFile(const std::string& path);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    std::string_view bytes() const { return {data_, size_}; }

private:
    const char* data_ = nullptr;
    std::size_t size_ = 0;
    void* mapping_ = nullptr;
};

}  // namespace strata
