#pragma once

#include "core/port.h"
#include "data/image.h"

namespace strata {

using ImageInport = Inport<Image>;
using ImageMultiInport = MultiInport<Image>;
using ImageOutport = Outport<Image>;

}  // namespace strata
