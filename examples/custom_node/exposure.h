#pragma once
// An example of a user's own node type: Exposure, which scales scene-linear colour by 2^stops.
// It registers exactly as kage's built-in nodes do; exposure_test.cpp tests it with
// kage::testing::NodeHarness.
#include <memory>

namespace kage {
class NodeType;
}

std::unique_ptr<kage::NodeType> makeExposureNode();
