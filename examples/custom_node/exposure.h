#pragma once
// An example of a user's own node type: Exposure, which scales scene-linear colour by 2^stops.
// It registers exactly as kage's built-in nodes do: plugin.cpp makes it a plugin that kage and
// kage-view load from KAGE_PLUGIN_PATH, and exposure_test.cpp tests it with
// kage::testing::NodeHarness. Built against the installed SDK (CMakeLists.txt, docs/api.md).
#include <memory>

namespace kage {
class NodeType;
}

std::unique_ptr<kage::NodeType> makeExposureNode();
