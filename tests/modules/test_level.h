#pragma once

// A port type of the test modules' own: plugin_test makes and draws it, plugin_test_extra
// (another module) changes it, so the tests see a module's data type cross module boundaries.

#include <string_view>

#include "core/port.h"

namespace plugin_test {

struct TestLevel {
    static constexpr std::string_view kDataTypeName = "TestLevel";
    double level = 0.0;
};

using TestLevelInport = strata::Inport<TestLevel>;
using TestLevelOutport = strata::Outport<TestLevel>;

}  // namespace plugin_test
