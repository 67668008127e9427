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
// Ctrl-C). Both are called on the running thread, between processors: the safe points where a
// run can stop without leaving a processor half done.
struct RunControl {
    // Asked before each processor; true stops the run with RunCancelled.
    std::function<bool()> cancelled;
    // Told before each processor that runs: it, its 1-based place among the processors that
    // will run, and their count.
    std::function<void(const Processor&, std::size_t index, std::size_t count)> starting;
};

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
