// A plugin whose registration throws after it has registered one type: the loader must register
// none of it.
#include <kage/core/error.h>
#include <kage/graph/node_type.h>
#include <kage/plugin.h>

namespace {
class Leftover final : public kage::NodeType {
public:
    Leftover() : NodeType("Leftover", 1, "registered before the registration failed")
    {
        addInput({"in", kage::imagePort, false, "an image"});
        addOutput({"out", kage::imagePort, false, "the image"});
    }
    kage::Result compute(const kage::Context&, int) const override { throw kage::Error("never computed"); }
};
} // namespace

KAGE_PLUGIN(registry)
{
    registry.add(std::make_unique<Leftover>());
    throw kage::Error("the licence server is unreachable");
}
