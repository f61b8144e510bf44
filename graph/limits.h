#pragma once
// What kage refuses to grow past, stated once. Each limit is checked where the thing grows, and
// its error names the file, node or group chain and gives the limit, so that a hostile or mistaken
// graph gets one clear error instead of a stack overflow, a loop past the end of int or
// std::bad_alloc. docs/errors.md shows each refusal; README.md (Hardening) lists them.
#include <cstddef>

namespace kage::limits {

// Levels of objects and arrays in a graph file (and in a --set value). A graph needs about eight
// (nodes, a node, params, keys, a key, a colour); the rest is for free-form "ui" metadata. Writing
// JSON back out recurses once a level.
inline constexpr int jsonDepth = 100;

// Group files instantiated inside group files: loading recurses once a level.
inline constexpr int groupDepth = 32;

// Nodes once groups are flattened (graph/exec.h): ten small group files, each instancing the
// next ten times, would otherwise ask for ten billion.
inline constexpr size_t flatNodes = 1'000'000;

// Nodes on the longest chain of inputs after flattening. Hashing, frame ranges and pulling a
// result go down a chain by recursion (graph/evaluator.cpp). Measured (kage render, 2026-12): a
// chain of Merges takes about 3.2 KiB of stack a node, of Grades 1.3 KiB; 1,000 Merges render
// with a 4 MiB stack and not with 3 MiB, so 1,000 deep keeps a margin of two inside the 8 MiB of
// the main thread, which evaluates a render's frames.
inline constexpr int chainDepth = 1'000;

// Every frame number, whatever it comes from (--frames, the graph's settings, the files a Read
// finds, a key, a time node's arithmetic): at most this far from 0, so that a frame number plus
// an offset never leaves int, and a frame prints as digits.
inline constexpr int frameNumber = 100'000'000;

// Frames in one render's list.
inline constexpr size_t frameCount = 1'000'000;

} // namespace kage::limits
