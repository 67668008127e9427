#pragma once

#include <functional>
#include <string>
#include <vector>

namespace strata {

enum class LogLevel { Debug = 0, Info = 1, Warn = 2, Error = 3 };

struct LogMessage {
    LogLevel level;
    std::string source;  // who logs: a processor identifier, "gl", "workspace", ...
    std::string text;
};

// Process-wide log. The default sink prints warnings and errors to stderr; tests install their own
// sink to count error messages (the "create every processor" test fails on any error).
class Log {
public:
    using Sink = std::function<void(const LogMessage&)>;

    static void write(LogLevel level, const std::string& source, const std::string& text);
    static void debug(const std::string& source, const std::string& text);
    static void info(const std::string& source, const std::string& text);
    static void warn(const std::string& source, const std::string& text);
    static void error(const std::string& source, const std::string& text);

    // Replaces the sink; returns the previous one so a scope can restore it.
    static Sink setSink(Sink sink);
    static void setMinimumLevel(LogLevel level);
    static LogLevel minimumLevel();
};

// Installs a sink for the lifetime of the object and restores the previous one afterwards.
class ScopedLogCapture {
public:
    ScopedLogCapture();
    ~ScopedLogCapture();
    ScopedLogCapture(const ScopedLogCapture&) = delete;
    ScopedLogCapture& operator=(const ScopedLogCapture&) = delete;

    int count(LogLevel level) const;
    const std::vector<LogMessage>& messages() const { return messages_; }

private:
    std::vector<LogMessage> messages_;
    Log::Sink previous_;
    LogLevel previousLevel_;
};

}  // namespace strata
