#pragma once

// Batch ranges of `strata run` and Python's Network.sweep(): which frames of an animation
// (--frames A:B[:STEP]) and which values of a parameter sweep (--sweep ID.PROP=V1,V2,... or
// net.sweep("ID.PROP", [V1, V2, ...])) to render, as a flat list of items that one process
// renders in order or the ranks of an MPI job split between them. One piece of code for both
// front doors, so a Python sweep checks its values and names its files as the command line.

#include <string>
#include <vector>

#include "core/json_format.h"

namespace strata {

class Network;

// Frames first <= i < last, every step-th. `text` is "A:B" or "A:B:STEP" (a half-open range,
// as Python's slices); `frameCount` is the animation's length. Bad text, an empty range, a
// step below 1 or a range past the animation are UsageErrors naming the option and the value.
struct FrameRange {
    int first = 0;
    int last = 0;
    int step = 1;
};
FrameRange parseFrameRange(const std::string& text, int frameCount);

// One --sweep: a property path and its values, each as JSON when it parses as JSON (like --set),
// else a string. Values are split at the commas outside brackets, braces and quotes, so
// `look.color=[1,0,0],[0,0,1]` has two values.
struct SweepAxis {
    std::string path;                 // "id.property"
    std::vector<std::string> texts;   // as written
    std::vector<Json> values;         // as set
    std::vector<std::string> labels;  // in file names: texts with only [A-Za-z0-9._+-] kept
};
SweepAxis parseSweep(const std::string& text);

// The axis of `path` over `values` given as JSON (Python's sweep): a string's text is the
// string, any other value's its compact JSON. Errors (a value given twice, none given) are
// UsageErrors starting with `who` and the path.
SweepAxis sweepAxis(const std::string& path, const std::vector<Json>& values,
                    const std::string& who);

// Checks every axis against the network: the property exists and takes every value (set, then
// the original value restored). Errors are UsageErrors naming `who` (as "--sweep"), the path and
// the value.
void checkSweep(Network& network, const std::vector<SweepAxis>& axes,
                const std::string& who = "--sweep");

// One image set to render: an animation frame (-1: none) and one value index per sweep axis.
struct BatchItem {
    int frame = -1;
    std::vector<std::size_t> values;
    std::string suffix;  // the ImageWriters' file-name suffix: "_path=label" per axis
};

// The product of the frames (empty: no animation) and the sweep axes, the frame varying fastest,
// so a rank's consecutive items share sweep values. Throws a UsageError starting with `who` when
// two items would write the same file (labels that differ only in dropped characters).
std::vector<BatchItem> batchItems(const std::vector<int>& frames,
                                  const std::vector<SweepAxis>& axes,
                                  const std::string& who = "--sweep");

}  // namespace strata
