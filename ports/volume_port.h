#pragma once

#include "core/port.h"
#include "data/volume.h"

namespace strata {

using VolumeInport = Inport<Volume>;
using VolumeMultiInport = MultiInport<Volume>;
using VolumeOutport = Outport<Volume>;

}  // namespace strata
