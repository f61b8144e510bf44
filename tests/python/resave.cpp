// The C++ writer's text of a graph file, for the Python tests' round trip: loads the graph as kage
// does (its group files, the plugins its settings name) and prints saveGraph's text.
#include "graph/format.h"
#include "graph/registry.h"

#include <iostream>

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::cerr << "usage: kage_test_resave GRAPH\n";
        return 2;
    }
    try {
        kage::LoadOptions options;
        options.plugins = &kage::Registry::global();
        std::cout << kage::saveGraph(kage::loadGraph(argv[1], kage::Registry::global(), options), kage::Registry::global());
    } catch (const std::exception& e) {
        std::cerr << "kage_test_resave: " << e.what() << "\n";
        return 2;
    }
    return 0;
}
