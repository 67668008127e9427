#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/property.h"

namespace strata {

// Which step of a time series (.pvd) to read: by its index (the value rounded to the nearest
// whole number; 0 is the first step in time order) or by its time value (the last step whose
// time is at or before the value; values before the first step take the first).
struct SeriesTime {
    enum class Mode { Index, Value };
    Mode mode = Mode::Index;
    double value = 0.0;
};

// The choices of the sources' `timeMode` property: "index" and "value".
const std::vector<EnumProperty<SeriesTime::Mode>::Choice>& seriesTimeModes();

// One step of a series: the file (resolved against the .pvd's folder) and its time.
struct SeriesStep {
    std::string file;
    double time = 0.0;
};

// The steps of a ParaView collection (.pvd: <VTKFile type="Collection"> with one <DataSet
// timestep="..." file="..."/> per step), in time order; steps without a timestep take their
// index as time. Every step's file must exist and be a regular file. Throws Error
// "<who>: '<path>': <what>": not a collection, no steps, two steps at the same time (parts),
// "step 2 of 3 (time 0.5) 'run/t1.vtu': file not found".
std::vector<SeriesStep> readPvdSeries(const std::string& path, const std::string& who);

// The index of the step `time` selects. Throws Error "<who>: '<path>': time index 5 is out of
// range (the series has 3 steps, 0 to 2)".
std::size_t selectSeriesStep(const std::vector<SeriesStep>& steps, const SeriesTime& time,
                             const std::string& path, const std::string& who);

// What a source would read now, as a stamp to compare with the stamp of its last read: the file
// (for a .pvd, the step `time` selects) with its size and modification time. A source whose
// only change is a new time that selects the step it already holds keeps its data, so nothing
// downstream of it runs again. Throws the errors of readPvdSeries and selectSeriesStep.
std::string sourceReadStamp(const std::string& path, const SeriesTime& time,
                            const std::string& who);

// What a reader read: for a series, the step and its file.
struct SeriesInfo {
    std::size_t steps = 0;  // 0: not a series
    std::size_t step = 0;
    double time = 0.0;
    std::string file;
};

}  // namespace strata
