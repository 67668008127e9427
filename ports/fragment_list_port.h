#pragma once

#include "core/port.h"
#include "data/fragment_list.h"

namespace strata {

using FragmentListInport = Inport<FragmentList>;
using FragmentListOutport = Outport<FragmentList>;

}  // namespace strata
