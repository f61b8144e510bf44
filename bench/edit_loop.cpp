// The C++ side of bench/python_overhead.py: the loop its Python side runs, in C++, on the same
// graph file. `edit`: each iteration sets the shadow's light azimuth (already set in the graph, so
// the edit is in place, as kage-view and kage.Graph.set make it) to a value not seen before and
// pulls the preview's whole picture at frame 1 on the same evaluator; `cached`: the preview pulled
// again with no edit (a cached result: hashing and the cache lookup). Prints one JSON line with the
// median and 90th percentile of an iteration, in milliseconds.
//
//   kage_edit_loop GRAPH edit|cached ITERATIONS WARMUP
#include "core/cache.h"
#include "graph/evaluator.h"
#include "graph/format.h"
#include "graph/registry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace kage;

int main(int argc, char** argv)
{
    if (argc != 5) {
        std::fprintf(stderr, "usage: kage_edit_loop GRAPH edit|cached ITERATIONS WARMUP\n");
        return 2;
    }
    const std::string mode = argv[2];
    const int iterations = std::stoi(argv[3]), warmup = std::stoi(argv[4]);
    LoadOptions options;
    Graph graph = loadGraph(argv[1], Registry::global(), options);
    Cache cache(size_t(2) << 30);  // kage.Evaluator's default budget
    const ExecGraph exec = compile(graph, Registry::global());
    Evaluator eval(exec, cache);
    const Source preview = *exec.resolve("preview");
    const ParamSpec& spec = *findParamSpec(graph.nodes.at("shadow"), nullptr, "light_azimuth");
    ParamValue& azimuth = graph.nodes.at("shadow").params.at("light_azimuth");
    double value = 0;
    std::vector<double> ms;
    for (int i = 0; i < warmup + iterations; ++i) {
        const auto start = std::chrono::steady_clock::now();
        if (mode == "edit") {
            value += 1;
            // As kage.Graph.set: the value parsed and checked against the spec, set in place.
            azimuth = parseParamValue(std::to_string(20 + std::fmod(value, 40.0) + value * 1e-6), spec, "light_azimuth");
        }
        const ImagePtr out = eval.pullImage(preview, 1, 0);
        const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        if (i >= warmup) ms.push_back(t);
    }
    std::sort(ms.begin(), ms.end());
    std::printf("{\"side\": \"C++\", \"mode\": \"%s\", \"median_ms\": %.6f, \"p90_ms\": %.6f}\n", mode.c_str(), ms[ms.size() / 2],
                ms[ms.size() * 9 / 10]);
    return 0;
}
