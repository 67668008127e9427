#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/json_format.h"
#include "gl/unique_name.h"

namespace strata::gl {

// GPU time of the commands between begin() and end() (GL_TIME_ELAPSED). GL allows one such
// query to run at a time, so queries cannot nest.
class TimerQuery {
public:
    TimerQuery() = default;  // the GL name is created by the first begin()
    TimerQuery(TimerQuery&& other) noexcept;
    TimerQuery& operator=(TimerQuery&& other) noexcept;
    ~TimerQuery();

    void begin();
    void end();
    bool running() const { return state_ == State::Running; }
    // True when the result can be read without waiting.
    bool available() const;
    // Waits for the GPU; throws Error unless begin() and end() were called.
    double milliseconds() const;

private:
    enum class State { Idle, Running, Ended };
    UniqueName<DeleteQuery> id_;
    State state_ = State::Idle;
};

// Named GPU timings for a frame: begin("capture") ... end(), begin("resolve") ... end(), then
// collect(). At most one pass is open at a time; a pass timed twice appears twice.
class GpuTimers {
public:
    void begin(const std::string& pass);
    void end();
    bool open() const { return open_; }
    // Pass name -> milliseconds in begin() order; waits for the GPU, then starts over.
    std::vector<std::pair<std::string, double>> collect();
    // collect(), each pass's milliseconds added to statistics["gpuMilliseconds"][pass] (nothing
    // written without a pass): a pass timed more than once, or in every tile of a frame, is
    // summed.
    void collectInto(Json& statistics);

private:
    GLuint query(std::size_t index);
    std::vector<UniqueName<DeleteQuery>> stamps_;  // two per pass, reused from frame to frame
    std::vector<std::string> passes_;
    bool open_ = false;
};

}  // namespace strata::gl
