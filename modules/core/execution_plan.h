#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "error.h"
#include "json_format.h"

namespace strata {

class Network;
class Processor;

struct ProcessorRunRecord {
    std::string identifier;
    std::string type;
    double milliseconds = 0;
    // The process's resident memory after the processor ran and its peak so far: where the peak
    // rises is the processor that raised it; what stays is what it holds.
    std::uint64_t residentBytes = 0;
    std::uint64_t peakResidentBytes = 0;
    Json statistics;  // the processor's own figures (Processor::statistics()), may be empty
};

// What one run of a plan did.
struct RunStatistics {
    std::vector<ProcessorRunRecord> ran;
    double milliseconds = 0;

    bool didRun(const std::string& identifier) const;
    Json toJson() const;
};

// Thrown by ExecutionPlan::run when its RunControl asked it to stop. The processors that ran
// keep their results; the others stay invalid, so the next run goes on from there.
class RunCancelled : public Error {
public:
    using Error::Error;
};

// How a caller follows and stops a run (the editor's progress and Cancel button, Python's
// Ctrl-C and progress bar). Every function is called on the running thread, at safe points: where
// a run can stop without leaving a processor half done. They are between processors, and inside
// a processor wherever it calls runCheckpoint (the compositor between bands of rows).
struct RunControl {
    // Asked at each safe point; true stops the run with RunCancelled.
    std::function<bool()> cancelled;
    // Asked instead of `cancelled` at the safe points inside a processor, when set: a caller
    // that stops a run only to serve something else first (the editor's next edit) lets a
    // processor's started work finish, and stops it inside only for the user's Cancel.
    std::function<bool()> cancelledInside;
    // Told before each processor that runs: it, its 1-based place among the processors that
    // will run, and their count.
    std::function<void(const Processor&, std::size_t index, std::size_t count)> starting;
    // Told by a processor that reports its own progress: the fraction of its work done (0 to 1)
    // and what it is doing ("resolve").
    std::function<void(const Processor&, double fraction, const std::string& stage)> progress;
    // Whether processors split their work into pieces with safe points between them (the
    // compositor's bands: a wait for the GPU after each). The command line's Ctrl-C stops
    // between processors only, so that its frames keep one pass.
    bool split = true;
};

// A safe point inside a processor's process(), for work long enough that a user waits on it.
// Tells the RunControl of the run in progress on this thread how far the processor is, then
// throws RunCancelled if the control asks to stop, so call it only where stopping leaves the
// processor able to run again (its outputs keep their last results; it stays invalid). Does
// nothing outside ExecutionPlan::run or when the run has no control.
void runCheckpoint(double fraction, const std::string& stage);

// Whether the run in progress on this thread has a control that follows or can stop it: a
// processor may split its work into pieces with runCheckpoint between them only then, so an
// unfollowed run (strata run, a benchmark) keeps its single pass.
bool runIsFollowed();

// The compiled, immutable form of a network: the processors that feed the requested sinks, in
// topological order. Running it processes only the invalid ones; a processor whose outputs
// nobody in the plan needs is not run at all.
class ExecutionPlan {
public:
    const std::vector<Processor*>& order() const { return order_; }
    bool contains(const Processor* processor) const;

    // Runs every invalid processor in order. The first failure is rethrown as an Error that
    // names the processor.
    RunStatistics run() const;
    // The same, followed and stoppable through `control`.
    RunStatistics run(const RunControl& control) const;

    // Graphviz DOT of the plan: its processors in order and the connections between them.
    std::string toDot() const;

private:
    friend class Network;
    ExecutionPlan(const Network& network, std::vector<Processor*> order);

    const Network* network_;
    std::uint64_t revision_;
    std::vector<Processor*> order_;
};

}  // namespace strata
