#pragma once
// The graph as submitted, written into the job folder so that the farm renders it even if the
// artist edits the original meanwhile. Its Read files, OCIO config and plugins are made absolute
// (they stay where they are, on the shared filesystem); its group files are frozen too, into
// groups/, and it points at those. A Write's file stays as written: relative ones go under the
// job's --output-dir.
//
// Freezes `graph` (loaded from its path) in place: every group file it uses, nested ones too, is
// written frozen into `groupsDir` (kage's own library groups among them), and the graph's nodes
// point at those copies. Write it into the job folder with writeGraph afterwards.
#include <string>

namespace kage {

struct Graph;
class Registry;

void freezeGraph(Graph& graph, const Registry& registry, const std::string& groupsDir);

} // namespace kage
