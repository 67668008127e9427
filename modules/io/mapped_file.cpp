#include "mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.h"
#include "reader_support.h"

namespace strata {

MappedFile::MappedFile(const std::string& path) {
    if (const auto problem = notARegularFile(path)) {
        throw Error(*problem);
    }
    // O_NONBLOCK: a path that became a FIFO since the check must not block the open.
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        throw Error("cannot open the file");
    }
    struct stat info {};
    if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
        ::close(fd);
        throw Error("cannot open the file (not a regular file)");
    }
    size_ = static_cast<std::size_t>(info.st_size);
    if (size_ > 0) {
        mapping_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
        if (mapping_ == MAP_FAILED) {
            mapping_ = nullptr;
            ::close(fd);
            throw Error("cannot map the file into memory");
        }
        data_ = static_cast<const char*>(mapping_);
    }
    ::close(fd);
}

MappedFile::~MappedFile() {
    if (mapping_) {
        ::munmap(mapping_, size_);
    }
}

}  // namespace strata
