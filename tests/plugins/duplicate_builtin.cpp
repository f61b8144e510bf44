// A plugin that registers a type named as a built-in (Blur), beside one of its own.
#include <kage/core/error.h>
#include <kage/graph/node_type.h>
#include <kage/plugin.h>

namespace {
class Named final : public kage::NodeType {
public:
    explicit Named(const std::string& name) : NodeType(name, 1, "a type of the duplicate_builtin test plugin")
    {
        addInput({"in", kage::imagePort, false, "an image"});
        addOutput({"out", kage::imagePort, false, "the image"});
    }
    kage::Result compute(const kage::Context&, int) const override { throw kage::Error("never computed"); }
};
} // namespace

KAGE_PLUGIN(registry)
{
    registry.add(std::make_unique<Named>("Sharpen"));
    registry.add(std::make_unique<Named>("Blur"));
}
