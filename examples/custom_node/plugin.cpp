// Exposure as a plugin: the library's one exported function, which kage calls with its registry.
#include "exposure.h"

#include <kage/graph/node_type.h>
#include <kage/plugin.h>

KAGE_PLUGIN(registry)
{
    registry.add(makeExposureNode());
}
