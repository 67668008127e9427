#include "limits.h"

#include <sys/resource.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace strata {

namespace {

// Without sysconf's answer (it never fails on Linux) the limit is a size every machine Strata
// runs on can allocate.
constexpr std::uint64_t kFallbackLimit = std::uint64_t(4) << 30;

std::uint64_t quarterOfPhysicalMemory() {
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long pageSize = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || pageSize <= 0) {
        return kFallbackLimit;
    }
    const auto bytes =
        checkedMultiply(static_cast<std::uint64_t>(pages), static_cast<std::uint64_t>(pageSize));
    return bytes ? *bytes / 4 : kFallbackLimit;
}

}  // namespace

std::optional<std::uint64_t> checkedMultiply(std::uint64_t a, std::uint64_t b) {
    std::uint64_t out = 0;
    if (__builtin_mul_overflow(a, b, &out)) {
        return std::nullopt;
    }
    return out;
}

std::optional<std::uint64_t> checkedAdd(std::uint64_t a, std::uint64_t b) {
    std::uint64_t out = 0;
    if (__builtin_add_overflow(a, b, &out)) {
        return std::nullopt;
    }
    return out;
}

std::optional<std::uint64_t> parseByteCount(std::string_view text) {
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) {
        text.remove_prefix(1);
    }
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
        text.remove_suffix(1);
    }
    double number = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), number);
    if (ec != std::errc() || end == text.data()) {
        return std::nullopt;
    }
    std::string suffix;
    for (const char* c = end; c != text.data() + text.size(); ++c) {
        suffix += static_cast<char>(std::toupper(static_cast<unsigned char>(*c)));
    }
    double unit = 1;
    if (!suffix.empty() && suffix != "B") {
        const std::string prefixes = "KMGT";
        const auto power = prefixes.find(suffix.front());
        const std::string rest = suffix.substr(1);
        if (power == std::string::npos || !(rest.empty() || rest == "B" || rest == "IB")) {
            return std::nullopt;
        }
        unit = std::ldexp(1.0, 10 * static_cast<int>(power + 1));
    }
    const double bytes = std::floor(number * unit);
    // 2^64 is the first double beyond the range of uint64_t.
    if (!std::isfinite(bytes) || bytes < 1 || bytes >= 18446744073709551616.0) {
        return std::nullopt;
    }
    return static_cast<std::uint64_t>(bytes);
}

std::uint64_t allocationLimitBytes() {
    const char* value = std::getenv("STRATA_MAX_ALLOCATION");
    if (!value || !*value) {
        return quarterOfPhysicalMemory();
    }
    const auto bytes = parseByteCount(value);
    if (!bytes) {
        throw UsageError("STRATA_MAX_ALLOCATION: '" + std::string(value) +
                         "' is not a byte count (examples: 1000000, 512M, 4G)");
    }
    return *bytes;
}

std::string formatBytes(std::uint64_t bytes) {
    if (bytes < 1024) {
        return std::to_string(bytes) + " bytes";
    }
    static const char* const units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double value = static_cast<double>(bytes) / 1024.0;
    std::size_t unit = 0;
    while (value >= 1024.0 && unit + 1 < std::size(units)) {
        value /= 1024.0;
        ++unit;
    }
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.1f %s", value, units[unit]);
    return buffer;
}

std::string formatCount(std::uint64_t count) {
    if (count < 1000000) {
        return std::to_string(count);
    }
    // Three significant digits, written "4.8e10" rather than printf's "4.8e+10".
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.2e", static_cast<double>(count));
    std::string text(buffer);
    const auto e = text.find('e');
    std::string mantissa = text.substr(0, e);
    while (mantissa.back() == '0') {
        mantissa.pop_back();
    }
    if (mantissa.back() == '.') {
        mantissa.pop_back();
    }
    const int exponent = std::atoi(text.c_str() + e + 1);
    return mantissa + "e" + std::to_string(exponent);
}

SizeClaim& SizeClaim::times(std::uint64_t factor, std::string_view unit) {
    if (!text_.empty()) {
        text_ += " x ";
    }
    text_ += std::to_string(factor);
    if (!unit.empty()) {
        text_ += ' ';
        text_ += unit;
    }
    if (!overflow_) {
        const auto product = checkedMultiply(value_, factor);
        overflow_ = !product;
        value_ = product.value_or(0);
    }
    return *this;
}

std::string SizeClaim::describe(std::string_view unit) const {
    if (overflow_) {
        return text_ + " = more than 2^64 " + std::string(unit);
    }
    return text_ + " = " + formatCount(value_) + " " + std::string(unit);
}

std::optional<std::string> allocationProblem(const SizeClaim& claim) {
    const std::uint64_t limit = allocationLimitBytes();
    if (!claim.overflows() && claim.value() <= limit) {
        return std::nullopt;
    }
    if (claim.overflows()) {
        return "header claims " + claim.text() + ", which overflows 64 bits";
    }
    return "header claims " + claim.describe() + ", more than the allocation limit of " +
           formatBytes(limit) + "; set STRATA_MAX_ALLOCATION to raise it";
}

double lowerByEnvironment(double bytes, const char* variable, const std::string& who) {
    const char* value = std::getenv(variable);
    if (!value || !*value)
        return bytes;
    const auto parsed = parseByteCount(value);
    if (!parsed) {
        throw Error(who + ": " + variable + " '" + value + "' is not a byte count (e.g. 512M, 4G)");
    }
    return std::min(bytes, double(*parsed));
}

std::uint64_t residentBytes() {
    std::ifstream statm("/proc/self/statm");
    std::uint64_t pages = 0, resident = 0;
    if (!(statm >> pages >> resident))
        return 0;
    return resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

void releaseFreedMemory() {
#ifdef __GLIBC__
    malloc_trim(0);
#endif
}

std::uint64_t peakResidentBytes() {
    struct rusage usage {};
    if (getrusage(RUSAGE_SELF, &usage) != 0)
        return residentBytes();
    // Kilobytes on Linux; the kernel updates it lazily, so it can trail what is resident now.
    return std::max(std::uint64_t(usage.ru_maxrss) * 1024u, residentBytes());
}

}  // namespace strata
