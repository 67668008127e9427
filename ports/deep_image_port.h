#pragma once

#include "core/port.h"
#include "data/deep_image.h"

namespace strata {

using DeepImageInport = Inport<DeepImage>;
using DeepImageOutport = Outport<DeepImage>;

}  // namespace strata
