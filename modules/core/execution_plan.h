#pragma once

#include <cstdint>
#include <string>
#include <vector>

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
