#include "logging.h"

#include <cstdio>
#include <mutex>

namespace strata {
namespace {

const char* levelName(LogLevel level) {
    switch (level) {
        case LogLevel::Debug:
            return "debug";
        case LogLevel::Info:
            return "info";
        case LogLevel::Warn:
            return "warning";
        case LogLevel::Error:
            return "error";
    }
    return "?";
}

void stderrSink(const LogMessage& message) {
    std::fprintf(stderr, "strata: %s: %s: %s\n", levelName(message.level), message.source.c_str(),
                 message.text.c_str());
}

struct LogState {
    std::mutex mutex;
    Log::Sink sink = stderrSink;
    LogLevel minimum = LogLevel::Warn;
};

LogState& state() {
    static LogState s;
    return s;
}

}  // namespace

void Log::write(LogLevel level, const std::string& source, const std::string& text) {
    auto& s = state();
    std::lock_guard lock(s.mutex);
    if (level < s.minimum || !s.sink)
        return;
    s.sink(LogMessage{level, source, text});
}

void Log::debug(const std::string& source, const std::string& text) {
    write(LogLevel::Debug, source, text);
}
void Log::info(const std::string& source, const std::string& text) {
    write(LogLevel::Info, source, text);
}
void Log::warn(const std::string& source, const std::string& text) {
    write(LogLevel::Warn, source, text);
}
void Log::error(const std::string& source, const std::string& text) {
    write(LogLevel::Error, source, text);
}

Log::Sink Log::setSink(Sink sink) {
    auto& s = state();
    std::lock_guard lock(s.mutex);
    std::swap(s.sink, sink);
    return sink;
}

void Log::setMinimumLevel(LogLevel level) {
    auto& s = state();
    std::lock_guard lock(s.mutex);
    s.minimum = level;
}

LogLevel Log::minimumLevel() {
    auto& s = state();
    std::lock_guard lock(s.mutex);
    return s.minimum;
}

ScopedLogCapture::ScopedLogCapture() : previousLevel_(Log::minimumLevel()) {
    previous_ = Log::setSink([this](const LogMessage& m) { messages_.push_back(m); });
    Log::setMinimumLevel(LogLevel::Debug);
}

ScopedLogCapture::~ScopedLogCapture() {
    Log::setSink(std::move(previous_));
    Log::setMinimumLevel(previousLevel_);
}

int ScopedLogCapture::count(LogLevel level) const {
    int n = 0;
    for (const auto& m : messages_)
        n += m.level == level ? 1 : 0;
    return n;
}

}  // namespace strata
