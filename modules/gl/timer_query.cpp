#include "gl/timer_query.h"

#include "core/error.h"

namespace strata::gl {

namespace {

// GL_INVALID_OPERATION, silently, is what GL does with a second running GL_TIME_ELAPSED
// query; tracking it here turns that into an exception.
thread_local const TimerQuery* tRunning = nullptr;

}  // namespace

TimerQuery::TimerQuery(TimerQuery&& other) noexcept
    : id_(std::move(other.id_)), state_(std::exchange(other.state_, State::Idle)) {
    if (tRunning == &other)
        tRunning = this;
}

TimerQuery& TimerQuery::operator=(TimerQuery&& other) noexcept {
    if (this != &other) {
        if (tRunning == this)
            tRunning = nullptr;
        id_ = std::move(other.id_);
        state_ = std::exchange(other.state_, State::Idle);
        if (tRunning == &other)
            tRunning = this;
    }
    return *this;
}

TimerQuery::~TimerQuery() {
    if (tRunning == this) {
        glEndQuery(GL_TIME_ELAPSED);
        tRunning = nullptr;
    }
}

void TimerQuery::begin() {
    if (state_ == State::Running)
        throw Error("TimerQuery: begin() while already running");
    if (tRunning) {
        throw Error(
            "TimerQuery: begin() while another timer query is running (GL allows one "
            "GL_TIME_ELAPSED query at a time)");
    }
    if (!id_) {
        GLuint id = 0;
        glCreateQueries(GL_TIME_ELAPSED, 1, &id);
        id_ = UniqueName<DeleteQuery>(id);
    }
    glBeginQuery(GL_TIME_ELAPSED, id_.get());
    state_ = State::Running;
    tRunning = this;
}

void TimerQuery::end() {
    if (state_ != State::Running)
        throw Error("TimerQuery: end() without begin()");
    glEndQuery(GL_TIME_ELAPSED);
    state_ = State::Ended;
    tRunning = nullptr;
}

bool TimerQuery::available() const {
    if (state_ != State::Ended)
        return false;
    GLint ready = GL_FALSE;
    glGetQueryObjectiv(id_.get(), GL_QUERY_RESULT_AVAILABLE, &ready);
    return ready == GL_TRUE;
}

double TimerQuery::milliseconds() const {
    if (state_ != State::Ended) {
        throw Error(state_ == State::Running ? "TimerQuery: milliseconds() before end()"
                                             : "TimerQuery: milliseconds() before begin()/end()");
    }
    GLuint64 nanoseconds = 0;
    glGetQueryObjectui64v(id_.get(), GL_QUERY_RESULT, &nanoseconds);
    return static_cast<double>(nanoseconds) * 1e-6;
}

// GpuTimers uses GL_TIMESTAMP pairs rather than GL_TIME_ELAPSED: Mesa's llvmpipe (the CI
// renderer) returns garbage for the first TIME_ELAPSED query of a context (seen: 1.8e9 ms for a
// 300 ms pass), while its timestamps are sound; on GPUs both are exact.
GLuint GpuTimers::query(std::size_t index) {
    while (stamps_.size() <= index) {
        GLuint id = 0;
        glCreateQueries(GL_TIMESTAMP, 1, &id);
        stamps_.emplace_back(id);
    }
    return stamps_[index].get();
}

void GpuTimers::begin(const std::string& pass) {
    if (open_) {
        throw Error("GpuTimers: begin('" + pass + "') while pass '" + passes_.back() +
                    "' is still open");
    }
    glQueryCounter(query(2 * passes_.size()), GL_TIMESTAMP);
    passes_.push_back(pass);
    open_ = true;
}

void GpuTimers::end() {
    if (!open_)
        throw Error("GpuTimers: end() without an open pass");
    glQueryCounter(query(2 * passes_.size() - 1), GL_TIMESTAMP);
    open_ = false;
}

std::vector<std::pair<std::string, double>> GpuTimers::collect() {
    if (open_)
        throw Error("GpuTimers: collect() while pass '" + passes_.back() + "' is open");
    std::vector<std::pair<std::string, double>> out;
    out.reserve(passes_.size());
    for (std::size_t i = 0; i < passes_.size(); ++i) {
        GLuint64 start = 0, stop = 0;
        glGetQueryObjectui64v(stamps_[2 * i].get(), GL_QUERY_RESULT, &start);
        glGetQueryObjectui64v(stamps_[2 * i + 1].get(), GL_QUERY_RESULT, &stop);
        out.emplace_back(passes_[i],
                         stop >= start ? static_cast<double>(stop - start) * 1e-6 : 0.0);
    }
    passes_.clear();
    return out;
}

void GpuTimers::collectInto(Json& statistics) {
    for (const auto& [pass, ms] : collect()) {
        Json& total = statistics["gpuMilliseconds"][pass];
        total = (total.is_number() ? total.get<double>() : 0.0) + ms;
    }
}

}  // namespace strata::gl
