#include "text_scanner.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "core/error.h"
#include "core/limits.h"
#include "reader_support.h"

namespace strata {

std::string TextScanner::readFile(const std::string& path) {
    if (const auto problem = notARegularFile(path)) {
        throw Error(*problem);
    }
    // O_NONBLOCK: should the path have become a FIFO since the check, opening it must not wait
    // for a writer; fstat then refuses it.
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        throw Error("cannot open the file");
    struct FdCloser {
        int fd;
        ~FdCloser() { ::close(fd); }
    } closer{fd};
    struct stat info {};
    if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode))
        throw Error("cannot open the file (not a regular file)");
    const auto size = static_cast<std::uint64_t>(info.st_size);
    const std::uint64_t limit = allocationLimitBytes();
    if (size > limit) {
        throw Error("the file holds " + formatBytes(size) + ", more than the allocation limit of " +
                    formatBytes(limit) + "; set STRATA_MAX_ALLOCATION to raise it");
    }
    // Exactly the size stat gave: a file that grows while it is read is not read without end.
    std::string text(static_cast<std::size_t>(size), '\0');
    std::size_t done = 0;
    while (done < text.size()) {
        const ssize_t got = ::read(fd, text.data() + done, text.size() - done);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0)
            throw Error(std::string("read error (") + std::strerror(errno) + ")");
        if (got == 0)
            break;
        done += static_cast<std::size_t>(got);
    }
    text.resize(done);
    return text;
}

void TextScanner::skipBlanks() {
    while (pos_ < text_.size()) {
        const char c = text_[pos_];
        if (c == '\n') {
            ++line_;
        } else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
            return;
        }
        ++pos_;
    }
}

bool TextScanner::next(std::string_view& token) {
    skipBlanks();
    if (pos_ >= text_.size())
        return false;
    const std::size_t begin = pos_;
    while (pos_ < text_.size()) {
        const char c = text_[pos_];
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v')
            break;
        ++pos_;
    }
    token = text_.substr(begin, pos_ - begin);
    tokenLine_ = line_;
    return true;
}

bool TextScanner::peek(std::string_view& token) {
    const std::size_t pos = pos_, line = line_, tokenLine = tokenLine_;
    const bool found = next(token);
    pos_ = pos;
    line_ = line;
    tokenLine_ = tokenLine;
    return found;
}

bool TextScanner::nextLine(std::string_view& line) {
    if (pos_ >= text_.size())
        return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r')
        line.remove_suffix(1);
    tokenLine_ = line_;
    pos_ = stop;
    if (pos_ < text_.size()) {
        ++pos_;
        ++line_;
    }
    return true;
}

std::size_t TextScanner::lineAhead() {
    skipBlanks();
    if (pos_ >= text_.size() && !text_.empty() && text_.back() == '\n') {
        return line_ - 1;
    }
    return line_;
}

std::vector<std::string_view> splitWords(std::string_view line) {
    std::vector<std::string_view> words;
    std::size_t i = 0;
    auto blank = [](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
    };
    while (i < line.size()) {
        while (i < line.size() && blank(line[i]))
            ++i;
        if (i >= line.size())
            break;
        const std::size_t begin = i;
        if (line[i] == '"') {
            const std::size_t close = line.find('"', i + 1);
            i = close == std::string_view::npos ? line.size() : close + 1;
        } else {
            while (i < line.size() && !blank(line[i]))
                ++i;
        }
        words.push_back(line.substr(begin, i - begin));
    }
    return words;
}

bool parseNumber(std::string_view token, double& value) {
    if (token.empty())
        return false;
    if (token.front() == '+') {
        token.remove_prefix(1);
        if (token.empty() || token.front() == '-' || token.front() == '+')
            return false;
    }
    const char* end = token.data() + token.size();
    const auto result = std::from_chars(token.data(), end, value);
    if (result.ptr != end)
        return false;
    if (result.ec == std::errc::result_out_of_range) {
        // from_chars leaves the value alone; strtod gives +-HUGE_VAL or the underflowed value.
        value = std::strtod(std::string(token).c_str(), nullptr);
        return true;
    }
    return result.ec == std::errc();
}

bool parseInteger(std::string_view token, long long& value) {
    if (!token.empty() && token.front() == '+')
        token.remove_prefix(1);
    if (token.empty())
        return false;
    const char* end = token.data() + token.size();
    const auto result = std::from_chars(token.data(), end, value);
    return result.ec == std::errc() && result.ptr == end;
}

std::string quoteToken(std::string_view token) {
    if (token.size() > 20)
        return "'" + std::string(token.substr(0, 20)) + "...'";
    return "'" + std::string(token) + "'";
}

}  // namespace strata
