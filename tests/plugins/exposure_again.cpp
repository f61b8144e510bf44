// A second plugin with a type named Exposure, as the example plugin's.
#include <kage/core/error.h>
#include <kage/graph/node_type.h>
#include <kage/plugin.h>

namespace {
class Exposure final : public kage::NodeType {
public:
    Exposure() : NodeType("Exposure", 1, "another studio's Exposure")
    {
        addInput({"in", kage::imagePort, false, "an image"});
        addOutput({"out", kage::imagePort, false, "the image"});
    }
    kage::Result compute(const kage::Context&, int) const override { throw kage::Error("never computed"); }
};
} // namespace

KAGE_PLUGIN(registry)
{
    registry.add(std::make_unique<Exposure>());
}
