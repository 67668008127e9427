#include "roles.h"

namespace strata {

std::vector<std::string> roleNames(const Processor& processor) {
    std::vector<std::string> names;
    if (roleOf<ViewRole>(processor))
        names.push_back("view");
    if (roleOf<FrameWriterRole>(processor))
        names.push_back("frameWriter");
    if (roleOf<BrickCompositorRole>(processor))
        names.push_back("brickCompositor");
    if (roleOf<PieceRole>(processor))
        names.push_back("piece");
    return names;
}

}  // namespace strata
