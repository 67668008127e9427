#pragma once

// Runs the `strata` executable the way a user does, for tests of the command line.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace strata::test {

struct CliResult {
    int exitCode;        // -1 when the command did not exit normally
    std::string output;  // stdout and stderr together
};

// `environment` is prefixed to the command line ("STRATA_GL=x"); `executable` defaults to the
// STRATA_EXECUTABLE the test was compiled with.
inline CliResult runStrata(const std::string& arguments, const std::string& environment = "",
                           const std::string& executable = STRATA_EXECUTABLE) {
    const std::string command = environment + " " + executable + " " + arguments + " 2>&1";
    CliResult r{-1, ""};
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe)
        return r;
    std::array<char, 4096> buffer;
    while (std::fgets(buffer.data(), buffer.size(), pipe))
        r.output += buffer.data();
    const int status = pclose(pipe);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

}  // namespace strata::test
