#pragma once

#include <stdexcept>
#include <string>

namespace strata {

// Runtime errors (bad files, bad workspaces, shader compile failures, bad public-API arguments).
// The message says who failed and with what values; the CLI prints it as one line and exits 1.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Errors in how a program was invoked (command-line arguments); the CLI exits 2 for these.
class UsageError : public Error {
public:
    using Error::Error;
};

// Joins items as "a, b, c" for error messages that list the allowed values.
template <typename Range>
std::string joinList(const Range& items, const char* separator = ", ") {
    std::string out;
    for (const auto& item : items) {
        if (!out.empty())
            out += separator;
        out += item;
    }
    return out;
}

}  // namespace strata
