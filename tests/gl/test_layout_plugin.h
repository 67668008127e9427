#pragma once

namespace strata::test {

// Registers "testSlots", an A-buffer layout written outside the renderer the way a plugin would
// add one: one C++ file (test_layout_plugin.cpp) and one GLSL file
// (tests/gl/glsl/test/slots_layout.glsl). Idempotent.
void registerSlotsLayout();

}  // namespace strata::test
