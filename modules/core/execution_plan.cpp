#include "execution_plan.h"

#include <algorithm>
#include <cassert>
#include <chrono>

#include "error.h"
#include "limits.h"
#include "network.h"

namespace strata {

bool RunStatistics::didRun(const std::string& identifier) const {
    return std::any_of(ran.begin(), ran.end(),
                       [&](const ProcessorRunRecord& r) { return r.identifier == identifier; });
}

Json RunStatistics::toJson() const {
    Json j;
    j["milliseconds"] = milliseconds;
    Json processors = Json::array();
    for (const auto& record : ran) {
        Json p;
        p["id"] = record.identifier;
        p["type"] = record.type;
        p["milliseconds"] = record.milliseconds;
        p["residentBytes"] = record.residentBytes;
        p["peakResidentBytes"] = record.peakResidentBytes;
        if (!record.statistics.empty())
            p["statistics"] = record.statistics;
        processors.push_back(std::move(p));
    }
    j["ran"] = std::move(processors);
    return j;
}

namespace {

// The run in progress on this thread, for runCheckpoint: a processor's process() does not see
// the plan that runs it. Saved and restored around each processor, so a run inside a run (a
// processor that runs a network of its own) reports to its own control.
struct CurrentRun {
    const RunControl* control = nullptr;
    const Processor* processor = nullptr;
};
thread_local CurrentRun currentRun;

bool follows(const RunControl* control) {
    return control && (control->cancelled || control->cancelledInside || control->progress);
}

std::string cancelledMessage(const Processor& processor, const std::string& where) {
    return "the run was cancelled " + where + " processor '" + processor.identifier() + "' (" +
           processor.info().identifier + ")";
}

}  // namespace

void runCheckpoint(double fraction, const std::string& stage) {
    const CurrentRun run = currentRun;
    if (!run.control || !run.processor)
        return;
    if (run.control->progress)
        run.control->progress(*run.processor, std::clamp(fraction, 0.0, 1.0), stage);
    const auto& cancelled =
        run.control->cancelledInside ? run.control->cancelledInside : run.control->cancelled;
    if (cancelled && cancelled())
        throw RunCancelled(cancelledMessage(*run.processor, "during the " + stage + " of"));
}

bool runIsFollowed() {
    return currentRun.processor && follows(currentRun.control) && currentRun.control->split;
}

ExecutionPlan::ExecutionPlan(const Network& network, std::vector<Processor*> order)
    : network_(&network), revision_(network.revision()), order_(std::move(order)) {}

bool ExecutionPlan::contains(const Processor* processor) const {
    return std::find(order_.begin(), order_.end(), processor) != order_.end();
}

RunStatistics ExecutionPlan::run() const {
    return run(RunControl{});
}

RunStatistics ExecutionPlan::run(const RunControl& control) const {
    assert(network_->revision() == revision_ && "running a stale plan: recompile after edits");
    using Clock = std::chrono::steady_clock;
    RunStatistics stats;
    std::vector<const Processor*> ran;
    const auto start = Clock::now();
    std::size_t index = 0;
    for (auto it = order_.begin(); it != order_.end(); ++it) {
        Processor* processor = *it;
        if (processor->isValid())
            continue;
        if (control.cancelled && control.cancelled())
            throw RunCancelled(cancelledMessage(*processor, "before"));
        if (control.starting) {
            // Counted now, not at the start: a processor's new output invalidates those after
            // it that were valid.
            const auto after = static_cast<std::size_t>(std::count_if(
                it + 1, order_.end(), [](const Processor* p) { return !p->isValid(); }));
            ++index;
            control.starting(*processor, index, index + after);
        }
        const auto before = Clock::now();
        struct Scope {
            CurrentRun saved = currentRun;
            ~Scope() { currentRun = saved; }
        } scope;
        currentRun = {&control, processor};
        try {
            processor->run();
        } catch (const RunCancelled&) {
            throw;
        } catch (const std::exception& e) {
            throw Error("processor '" + processor->identifier() + "' (" +
                        processor->info().identifier + ") failed: " + e.what());
        }
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - before).count();
        releaseFreedMemory();
        stats.ran.push_back({processor->identifier(), processor->info().identifier, ms,
                             residentBytes(), peakResidentBytes(), processor->statistics()});
        ran.push_back(processor);
    }
    // Read again at the end: a processor's work may go on inside a later one (a tiled frame's
    // collector captures each tile when the compositor asks), and its figures with it.
    for (std::size_t i = 0; i < ran.size(); ++i)
        stats.ran[i].statistics = ran[i]->statistics();
    stats.milliseconds = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    return stats;
}

static std::string dotNode(const Processor& p) {
    return "  \"" + p.identifier() + "\" [label=\"" + p.identifier() + "\\n" + p.info().identifier +
           "\"];\n";
}

static std::string dotEdge(const Connection& c) {
    return "  \"" + c.from->owner()->identifier() + "\" -> \"" + c.to->owner()->identifier() +
           "\" [label=\"" + c.from->identifier() + " → " + c.to->identifier() + "\"];\n";
}

std::string ExecutionPlan::toDot() const {
    std::string dot = "digraph plan {\n  rankdir=TB;\n  node [shape=box];\n";
    for (std::size_t i = 0; i < order_.size(); ++i) {
        dot += "  \"" + order_[i]->identifier() + "\" [label=\"" + std::to_string(i + 1) + ". " +
               order_[i]->identifier() + "\\n" + order_[i]->info().identifier + "\"];\n";
    }
    for (const auto& c : network_->connections()) {
        if (contains(c.from->owner()) && contains(c.to->owner()))
            dot += dotEdge(c);
    }
    return dot + "}\n";
}

std::string Network::toDot() const {
    std::string dot = "digraph network {\n  rankdir=TB;\n  node [shape=box];\n";
    for (const auto& p : processors_)
        dot += dotNode(*p);
    for (const auto& c : connections_)
        dot += dotEdge(c);
    for (const auto& l : links_) {
        dot += "  \"" + l.from->owner()->identifier() + "\" -> \"" + l.to->owner()->identifier() +
               "\" [style=dashed, label=\"" + l.from->identifier() + " = " + l.to->identifier() +
               "\"];\n";
    }
    return dot + "}\n";
}

}  // namespace strata
