#pragma once

#include "core/port.h"
#include "data/mesh.h"

namespace strata {

using MeshInport = Inport<Mesh>;
using MeshMultiInport = MultiInport<Mesh>;
using MeshOutport = Outport<Mesh>;

}  // namespace strata
