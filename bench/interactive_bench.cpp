// interactive: the example shot's graph, cache warm; each iteration edits one shadow parameter
// (light azimuth, ground row, blur sigma, a wall's distance behind the character, or the width
// of the shadow's boundary line) to a value not seen before and pulls the preview, as a
// drag in the viewer does. Reports the median time per edit (edit_median_ms) and how many nodes
// were recomputed per edit.
// coverage: the shadow group alone after a light edit, for an occluder whose data window covers
// a tenth of the 1920 x 1080 frame and one that covers all of it: the work follows the window.
//
//   build/release/bench/kage_bench --benchmark_filter=interactive
//   (interactive/light_azimuth_proxy: 4K at the viewer's 1/2 and 1/4 proxy;
//    interactive/light_azimuth_threads: 1080p on one thread and on two)
//   build/release/bench/kage_bench --benchmark_filter=coverage
// multiplane_light: the multiplane example (examples/multiplane.kage, SuperTux's art) at frame 12,
// the light of Tux's shadow edited and the finished picture pulled: at the shot's 1280 x 720 and
// with the camera's frame (and Tux's layer) at 1920 x 1080.
//   build/release/bench/kage_bench --benchmark_filter=multiplane_light
// viewer: a light edit as kage-view shows it in a 1600 x 1000 window (its model's proxyForZoom and
// requestRegion, as the app calls them), the frame fitted to the window or at 1:1 zoom on its
// centre, at 1920 x 1080, 3840 x 2160 and 7680 x 4320, over 200 edits: the median of all, of the
// first 40 (a drag's first fifth of a second) and of the rest.
//   build/release/bench/kage_bench --benchmark_filter=viewer
// pan: the multiplane example with its far plate a 16384 x 4096 tiled half-float OpenEXR, the
// camera panned across the whole plate in steps of a drag of its pan at display rate, each step
// pulled over kage-view's request for the camera's frame fitted to a 1600 x 1000 window, the
// cache the viewer's. Reports each step's median and 90th-percentile time, the plate's pixels
// decoded per step, the cache's bytes against its budget and the process's peak resident memory.
//   build/release/bench/kage_bench --benchmark_filter=pan
#include "core/cache.h"
#include "core/image_io.h"
#include "core/pixel_memory.h"
#include "graph/evaluator.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "nodes/shadow_map.h"

#include "apps/kage-view/model/view_region.h"

#include <OpenImageIO/imageio.h>
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>
#include <vector>

#include <sys/resource.h>

namespace fs = std::filesystem;
using namespace kage;

namespace {

// One drawn frame of the example character at the given size, made once per size.
std::string characterFrames(int w, int h)
{
    const fs::path dir = fs::temp_directory_path() / ("kage_bench_" + std::to_string(w) + "x" + std::to_string(h));
    if (!fs::exists(dir / "walk.0001.png")) {
        const std::string cmd = std::string(KAGE_MAKE_CHARACTER) + " " + dir.string() + " --frames 1 --width " + std::to_string(w) +
                                " --height " + std::to_string(h) + " > /dev/null";
        if (std::system(cmd.c_str()) != 0) throw std::runtime_error("make_character failed");
    }
    return dir.string();
}

std::string shotText(const std::string& frames, int w, int h)
{
    return R"({"kage": 1, "nodes": {
  "character": {"type": "Read", "params": {"file": ")" + frames + R"(/walk.####.png"}},
  "background": {"type": "Constant", "params": {"width": )" + std::to_string(w) + R"(, "height": )" + std::to_string(h) + R"(}},
  "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
             "params": {"blur_sigma": 2.0, "simplify_sigma": 1.5, "opacity": 0.6}},
  "under": {"type": "Composite", "inputs": {"A": "shadow", "B": "background"}},
  "preview": {"type": "Composite", "inputs": {"A": "character", "B": "under"}}
}})";
}

// The pc-th percentile of `v` (50: the median), as the figures below report it.
double percentile(std::vector<double> v, int pc)
{
    std::sort(v.begin(), v.end());
    return v[v.size() * size_t(pc) / 100];
}

// Times `edits` as a drag does: warms the cache to its steady state, then each iteration makes one
// edit (not timed: setting a parameter and compiling), pulls `what` over `region` (the whole
// frame when empty) at `proxy`, and records the pull's time; the median and 90th percentile are
// the figures.
struct DragTimes {
    std::vector<double> ms;
    double recomputed = 0;
    std::map<std::string, double> nodeSeconds;
};

template <class Edit>
DragTimes timeDrag(benchmark::State& state, Graph& graph, const std::string& what, double frame, int proxy,
                   std::optional<Box2i> region, Edit edit)
{
    Cache cache(size_t(1) << 30);  // the viewer's budget (RenderWorker)
    ExecGraph exec = compile(graph, Registry::global());
    auto pull = [&](Evaluator& e) {
        e.setProxy(proxy);
        const Source s = *exec.resolve(what);
        return region ? e.pullImage(s, frame, view::atProxy(*region, proxy)) : e.pullImage(s, frame, 0);
    };
    {
        Evaluator warm(exec, cache);
        pull(warm);
    }
    // A drag's steady state: the cache is full of earlier edits' results and evicts the oldest,
    // whose blocks the pixel pool hands to the next edit. Until then every result takes fresh
    // memory from the kernel (first_write shows what that costs), as in a drag's first second.
    // Warm until three edits in a row took no fresh block (or 400 edits).
    for (int i = 0, quiet = 0; i < 400 && quiet < 3; ++i) {
        const size_t fresh = pixel_memory::stats().mapped;
        edit();
        exec = compile(graph, Registry::global());
        Evaluator e(exec, cache);
        pull(e);
        quiet = cache.stats().evictions > 0 && pixel_memory::stats().mapped == fresh ? quiet + 1 : 0;
    }
    DragTimes t;
    for (auto _ : state) {
        edit();
        exec = compile(graph, Registry::global());
        const auto start = std::chrono::steady_clock::now();
        Evaluator eval(exec, cache);
        benchmark::DoNotOptimize(pull(eval));
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        state.SetIterationTime(s);
        t.ms.push_back(s * 1e3);
        for (const auto& [path, n] : eval.computeCounts()) t.recomputed += n;
        for (const auto& [path, seconds] : eval.computeSeconds()) t.nodeSeconds[path] += seconds;
    }
    // Over a longer drag, its first 40 edits apart from the rest: the warm-up above stops once no
    // pooled block (1 MiB and more) is fresh, but oneTBB's smaller blocks (a shadow's tint, a
    // blur's rows) still take fresh pages now and then for a few dozen edits more.
    if (t.ms.size() >= 80) {
        state.counters["edit_median_first40_ms"] = percentile({t.ms.begin(), t.ms.begin() + 40}, 50);
        state.counters["edit_median_after40_ms"] = percentile({t.ms.begin() + 40, t.ms.end()}, 50);
    }
    state.counters["edit_median_ms"] = percentile(t.ms, 50);
    state.counters["edit_p90_ms"] = percentile(t.ms, 90);
    state.counters["nodes_recomputed"] = benchmark::Counter(t.recomputed, benchmark::Counter::kAvgIterations);
    return t;
}

// range(2), when given: the proxy factor (1, 2, 4); range(3): the threads (0 for every core).
void interactive(benchmark::State& state, const std::string& param)
{
    const int w = int(state.range(0)), h = int(state.range(1));
    const int proxy = state.range(2) > 0 ? int(state.range(2)) : 1;
    std::optional<tbb::global_control> threads;
    if (state.range(3) > 0) threads.emplace(tbb::global_control::max_allowed_parallelism, size_t(state.range(3)));
    Graph graph = parseGraph(shotText(characterFrames(w, h), w, h), "bench.kage", Registry::global());
    // A receiver edit: a wall behind the character moves, the light and the character stay, so
    // the shadow map is reused (the shadow is computed on the general path, which a wall needs).
    if (param == "wall_distance") applySet(graph, Registry::global(), "shadow.wall=true");
    // The boundary line (BoundaryLine in the group), its width dragged.
    if (param == "boundary_width") applySet(graph, Registry::global(), "shadow.boundary_width=2");
    // A local blur: 6 pixels everywhere but an ellipse about the feet, whose sigma is dragged.
    if (param == "local_blur_region1_sigma") {
        for (const std::string& a : {std::string("shadow.local_blur_sigma=6"), std::string("shadow.local_blur_region1=true"), "shadow.local_blur_region1_falloff=" + std::to_string(w / 8)})
            applySet(graph, Registry::global(), a);
        applySet(graph, Registry::global(), "shadow.local_blur_region1_center=[" + std::to_string(w / 2) + ", " + std::to_string(h * 0.85) + "]");
        applySet(graph, Registry::global(), "shadow.local_blur_region1_radius=[" + std::to_string(w / 10) + ", " + std::to_string(h / 20) + "]");
    }
    double value = 0;
    auto edit = [&]() {
        value += 1;
        std::string v;
        if (param == "light_azimuth") v = std::to_string(20 + std::fmod(value, 40.0) + value * 1e-6);
        else if (param == "ground_row") v = std::to_string(h * 0.85 + std::fmod(value, 20.0) + value * 1e-6);
        else if (param == "wall_distance") v = std::to_string(20 + std::fmod(value, 40.0) + value * 1e-6);
        else if (param == "boundary_width") v = std::to_string(1 + std::fmod(value, 8.0) + value * 1e-6);
        else if (param == "local_blur_region1_sigma") v = std::to_string(std::fmod(value, 4.0) + value * 1e-6);
        // The lattice's top-right point dragged out and up: the tip stretched.
        else if (param == "lattice_point_0_3") v = "[" + std::to_string(10 + std::fmod(value, 30.0) + value * 1e-6) + ", " + std::to_string(-std::fmod(value, 20.0)) + "]";
        else v = std::to_string(1 + std::fmod(value, 4.0) + value * 1e-6);
        applySet(graph, Registry::global(), "shadow." + param + "=" + v);
    };
    const long mapsBefore = shadow::ShadowMap::renders();
    const DragTimes t = timeDrag(state, graph, "preview", 1, proxy, std::nullopt, edit);
    // Each node's own time per edit: which nodes an edit costs, and (with the threads given)
    // which scale and which not.
    for (const auto& [path, seconds] : t.nodeSeconds)
        state.counters[path + "_ms"] = 1e3 * seconds / double(t.ms.size());
    // Shadow maps rendered per edit: none for an edit of the receivers alone (a wall's distance).
    state.counters["maps_rendered"] = benchmark::Counter(double(shadow::ShadowMap::renders() - mapsBefore), benchmark::Counter::kAvgIterations);
    state.counters["pixels"] = double(w) * h;
}

// A light edit as the viewer shows it: range(2) 0 fitted to a 1600 x 1000 window, 1 at 1:1 zoom
// on the frame's centre. The proxy and the region are the viewer's own (view_region.h).
void viewer(benchmark::State& state)
{
    const int w = int(state.range(0)), h = int(state.range(1));
    const bool fitted = state.range(2) == 0;
    constexpr int windowW = 1600, windowH = 1000;
    const Box2i frame{0, 0, w, h};
    const float zoom = fitted ? std::min(float(windowW) / w, float(windowH) / h) : 1.0f;
    const int proxy = view::proxyForZoom(zoom);
    // The frame's pixels under the window, centred: all of the frame and a band beyond it
    // fitted, the window's worth about the centre at 1:1.
    const int vw = int(windowW / zoom), vh = int(windowH / zoom);
    const Box2i visible{(w - vw) / 2, (h - vh) / 2, (w - vw) / 2 + vw, (h - vh) / 2 + vh};
    const Box2i region = view::requestRegion(visible, frame);
    Graph graph = parseGraph(shotText(characterFrames(w, h), w, h), "bench.kage", Registry::global());
    double value = 0;
    auto edit = [&]() {
        value += 1;
        applySet(graph, Registry::global(), "shadow.light_azimuth=" + std::to_string(20 + std::fmod(value, 40.0) + value * 1e-6));
    };
    const DragTimes t = timeDrag(state, graph, "preview", 1, proxy, region, edit);
    for (const auto& [path, seconds] : t.nodeSeconds) state.counters[path + "_ms"] = 1e3 * seconds / double(t.ms.size());
    state.counters["proxy"] = proxy;
    state.counters["region_pixels"] = double(region.area());
    state.counters["computed_pixels"] = double(view::atProxy(region, proxy).area());
}

// The multiplane example, copied with its art into a folder laid out as the source tree is
// (examples/ beside render/example-art/), once.
std::string multiplaneExample()
{
    const fs::path dir = fs::temp_directory_path() / "kage_bench_multiplane";
    const fs::path graph = dir / "examples" / "multiplane.kage";
    if (!fs::exists(dir / "render" / "example-art" / "snow-ground.png") || !fs::exists(graph)) {
        fs::create_directories(dir / "examples");
        fs::copy_file(fs::path(KAGE_SOURCE_DIR) / "examples" / "multiplane.kage", graph, fs::copy_options::overwrite_existing);
        const std::string cmd = std::string(KAGE_SOURCE_DIR) + "/scripts/extract-example-art.sh '" + (dir / "render" / "example-art").string() + "' > /dev/null";
        if (std::system(cmd.c_str()) != 0) throw std::runtime_error("scripts/extract-example-art.sh failed (is supertux-data installed? scripts/setup.sh installs it)");
    }
    return graph.string();
}

// A 16384 x 4096 far plate (snow hills under a sky, with grain so that it compresses as a
// painted or shot plate does), written once as a tiled half-float ZIP OpenEXR of 64 x 64 tiles,
// a row of tiles at a time: kage's writer writes scanlines only.
constexpr int plateWidth = 16384, plateHeight = 4096;
std::string widePlate()
{
    const fs::path file = fs::temp_directory_path() / "kage_bench_plate_16384x4096.exr";
    if (fs::exists(file)) return file.string();
    const fs::path partial = fs::temp_directory_path() / "kage_bench_plate_16384x4096.partial.exr";
    constexpr int tile = 64;
    OIIO::ImageSpec spec(plateWidth, plateHeight, 4, OIIO::TypeDesc::HALF);
    spec.tile_width = spec.tile_height = tile;
    spec.attribute("compression", "zip");
    auto out = OIIO::ImageOutput::create(partial.string());
    if (!out || !out->open(partial.string(), spec)) throw std::runtime_error("cannot write " + partial.string() + ": " + OIIO::geterror());
    std::vector<float> band(size_t(plateWidth) * tile * 4);
    uint32_t grain = 12345;
    for (int y0 = 0; y0 < plateHeight; y0 += tile) {
        for (int y = y0; y < y0 + tile; ++y)
            for (int x = 0; x < plateWidth; ++x) {
                const double u = double(x) / plateWidth, v = double(y) / plateHeight;
                const double hill = 0.55 + 0.08 * std::sin(u * 40) + 0.05 * std::sin(u * 97 + 1.3) + 0.02 * std::sin(u * 301);
                grain = grain * 1664525u + 1013904223u;
                const float n = float(grain >> 8) / float(1 << 24) * 0.02f;
                float* p = &band[(size_t(y - y0) * plateWidth + size_t(x)) * 4];
                if (v > hill) p[0] = 0.8f + n, p[1] = 0.85f + n, p[2] = 0.9f + n;
                else p[0] = float(0.25 + 0.3 * v) + n, p[1] = float(0.35 + 0.3 * v) + n, p[2] = 0.7f + n;
                p[3] = 1;
            }
        if (!out->write_tiles(0, plateWidth, y0, y0 + tile, 0, 1, OIIO::TypeDesc::FLOAT, band.data()))
            throw std::runtime_error("cannot write " + partial.string() + ": " + out->geterror());
    }
    if (!out->close()) throw std::runtime_error("cannot write " + partial.string() + ": " + out->geterror());
    fs::rename(partial, file);
    return file.string();
}

// The CPU time the process has used, on all its threads: what a step costs apart from what the
// machine's other work takes of its cores.
double cpuSeconds()
{
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The process's resident memory now and at its peak (VmRSS, VmHWM), in bytes.
std::pair<double, double> residentBytes()
{
    std::ifstream status("/proc/self/status");
    double rss = 0, hwm = 0;
    for (std::string line; std::getline(status, line);) {
        if (line.rfind("VmRSS:", 0) == 0) rss = std::stod(line.substr(6)) * 1024;
        if (line.rfind("VmHWM:", 0) == 0) hwm = std::stod(line.substr(6)) * 1024;
    }
    return {rss, hwm};
}

// range(0) x range(1): the camera's frame (and Tux's layer and the vignette with it, as
// multiplane_light's). The camera's pan is dragged at frame 12 in steps of 24 pixels at the image
// plane (1440 pixels a second at 60 steps a second: the plate crossed in about ten seconds), from
// the plate's left edge to its right: the far layer (distance 300, seen at 1000 / 1300 of its
// size) moves 18.5 of its pixels a step. The nearer plates (3400 and 4608 wide) and Tux leave the
// view early in the pan: most steps show the far plate alone. kage-view shows the frame fitted,
// as it opens a graph (0.96 of the window, viewer_panel.cpp): 1280 x 720 at zoom 1.2 and
// 1920 x 1080 at 0.8, both at proxy 1; a step asks for what that request asks for.
void pan(benchmark::State& state)
{
    const int w = int(state.range(0)), h = int(state.range(1));
    Graph graph = loadGraph(multiplaneExample(), Registry::global());
    const auto set = [&](const std::string& a) { applySet(graph, Registry::global(), a); };
    set("far.file=" + widePlate());
    if (w != 1280 || h != 720) {
        for (const char* node : {"camera", "tux_canvas"}) {
            set(std::string(node) + ".width=" + std::to_string(w));
            set(std::string(node) + ".height=" + std::to_string(h));
        }
        set("vignette.center=[" + std::to_string(w / 2.0) + ", " + std::to_string(h / 2.0) + "]");
        set("vignette.radius=" + std::to_string(900.0 * h / 720));
    }
    constexpr int windowW = 1600, windowH = 1000;
    const Box2i frame{0, 0, w, h};
    const float zoom = std::min(float(windowW) / w, float(windowH) / h) * 0.96f;
    const int proxy = view::proxyForZoom(zoom);
    const int vw = int(std::ceil(windowW / zoom)), vh = int(std::ceil(windowH / zoom));
    const Box2i visible{(w - vw) / 2, (h - vh) / 2, (w - vw) / 2 + vw, (h - vh) / 2 + vh};
    const Box2i region = view::atProxy(view::requestRegion(visible, frame), proxy);
    // The pan that puts the far layer's view at the plate's edge: the view is w (plus the
    // request's band beyond the frame) over 1000 / 1300 (at zoom 1; the keyed zoom is larger, so
    // less) of the plate's pixels wide, centred on the plate at pan 0.
    const double k = 1000.0 / 1300.0;
    const int reach = int((plateWidth - region.width() / k) / 2) - 8;
    constexpr int step = 24;
    Cache cache(size_t(1) << 30);  // the viewer's budget (RenderWorker)
    ExecGraph exec;
    std::map<std::string, double> nodeSeconds;
    std::vector<double> cpuMs;  // the process's CPU time a pull, on every thread
    const auto pull = [&](int p) {
        set("camera.pan=[" + std::to_string(p) + ", 0]");
        exec = compile(graph, Registry::global());
        const double cpuStart = cpuSeconds();
        const auto start = std::chrono::steady_clock::now();
        Evaluator e(exec, cache);
        e.setProxy(proxy);
        benchmark::DoNotOptimize(e.pullImage(*exec.resolve("picture"), 12, region));
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        cpuMs.push_back(1e3 * (cpuSeconds() - cpuStart));
        for (const auto& [path, seconds] : e.computeSeconds()) nodeSeconds[path] += seconds;
        return s;
    };
    std::vector<double> ms, decoded;
    // Resident memory before the pan (the picture on screen) and its largest over each quarter
    // of the pan: a pan whose memory is bounded stops growing once the cache is full, however
    // far it goes.
    double rssStart = 0;
    std::array<double, 4> rssQuarter{};
    for (auto _ : state) {
        // The pan starts with the picture on screen: the first pull is not a step.
        pull(-reach);
        rssStart = residentBytes().first;
        for (int p = -reach + step; p <= reach; p += step) {
            const long long before = readStats().pixels;
            const double s = pull(p);
            ms.push_back(s * 1e3);
            decoded.push_back(double(readStats().pixels - before));
            double& rss = rssQuarter[std::min<size_t>(3, size_t(4.0 * (p + reach) / (2.0 * reach)))];
            rss = std::max(rss, residentBytes().first);
        }
        state.SetIterationTime(std::accumulate(ms.begin(), ms.end(), 0.0) / 1e3);
    }
    for (const auto& [path, seconds] : nodeSeconds) state.counters[path + "_ms"] = 1e3 * seconds / double(ms.size() + 1);
    state.counters["steps"] = double(ms.size());
    state.counters["step_median_ms"] = percentile(ms, 50);
    // And each quarter's: until the cache is full every result takes memory the kernel has not
    // given the process before (pixel_memory.h), so the first quarters are slower than the pan's
    // steady state.
    for (size_t q = 0; q < 4; ++q) {
        const std::vector<double> part(ms.begin() + std::ptrdiff_t(ms.size() * q / 4), ms.begin() + std::ptrdiff_t(ms.size() * (q + 1) / 4));
        state.counters["step_median_q" + std::to_string(q + 1) + "_ms"] = percentile(part, 50);
        state.counters["step_p90_q" + std::to_string(q + 1) + "_ms"] = percentile(part, 90);
    }
    state.counters["step_p90_ms"] = percentile(ms, 90);
    cpuMs.erase(cpuMs.begin());  // the pull before the pan
    state.counters["step_cpu_median_ms"] = percentile(cpuMs, 50);
    state.counters["step_max_ms"] = *std::max_element(ms.begin(), ms.end());
    state.counters["decoded_px_median"] = percentile(decoded, 50);
    state.counters["decoded_px_mean"] = std::accumulate(decoded.begin(), decoded.end(), 0.0) / double(decoded.size());
    state.counters["region_pixels"] = double(region.area());
    state.counters["cache_MiB"] = double(cache.bytes()) / (1 << 20);
    state.counters["cache_peak_MiB"] = double(cache.stats().peakBytes) / (1 << 20);
    state.counters["cache_budget_MiB"] = double(cache.budget()) / (1 << 20);
    state.counters["pool_MiB"] = double(pixel_memory::stats().pooledBytes) / (1 << 20);
    state.counters["rss_start_MiB"] = rssStart / (1 << 20);
    for (size_t q = 0; q < 4; ++q) state.counters["rss_max_q" + std::to_string(q + 1) + "_MiB"] = rssQuarter[q] / (1 << 20);
    state.counters["peak_rss_MiB"] = residentBytes().second / (1 << 20);
}

// range(0) x range(1): the camera's frame; at 1920 x 1080 Tux's layer and the vignette grow with it
// (the plates are what they are: the camera sees more of them).
void multiplane_light(benchmark::State& state)
{
    const int w = int(state.range(0)), h = int(state.range(1));
    Graph graph = loadGraph(multiplaneExample(), Registry::global());
    const auto set = [&](const std::string& a) { applySet(graph, Registry::global(), a); };
    if (w != 1280 || h != 720) {
        const double s = double(h) / 720;
        for (const char* node : {"camera", "tux_canvas"}) {
            set(std::string(node) + ".width=" + std::to_string(w));
            set(std::string(node) + ".height=" + std::to_string(h));
        }
        set("vignette.center=[" + std::to_string(w / 2.0) + ", " + std::to_string(h / 2.0) + "]");
        set("vignette.radius=" + std::to_string(900 * s));
    }
    double value = 0;
    auto edit = [&]() {
        value += 1;
        set("tux_shadow.light_azimuth=" + std::to_string(140 + std::fmod(value, 40.0) + value * 1e-6));
    };
    const DragTimes t = timeDrag(state, graph, "picture", 12, 1, std::nullopt, edit);
    for (const auto& [path, seconds] : t.nodeSeconds) state.counters[path + "_ms"] = 1e3 * seconds / double(t.ms.size());
    state.counters["pixels"] = double(w) * h;
}

// A fixed number of edits per size (a drag of a second or so), timed one by one: the median and
// the 90th percentile of the edits are the figures; Time is their mean.
void sizes(benchmark::internal::Benchmark* b)
{
    b->Args({1000, 600, 1, 0})->Args({1920, 1080, 1, 0})->Args({3840, 2160, 1, 0})->Iterations(40);
    b->ArgNames({"w", "h", "proxy", "threads"})->Unit(benchmark::kMillisecond)->UseManualTime();
}

// The viewer's proxy at 4K (a half and a quarter of the resolution), and one thread against two
// at 1080p: what the scaling target compares.
void proxies(benchmark::internal::Benchmark* b)
{
    b->Args({3840, 2160, 2, 0})->Args({3840, 2160, 4, 0})->Iterations(40);
    b->ArgNames({"w", "h", "proxy", "threads"})->Unit(benchmark::kMillisecond)->UseManualTime();
}
// Over 200 edits, as the viewer's (the first 40 and the rest apart).
void threads(benchmark::internal::Benchmark* b)
{
    b->Args({1920, 1080, 1, 1})->Args({1920, 1080, 1, 2})->Iterations(200);
    b->ArgNames({"w", "h", "proxy", "threads"})->Unit(benchmark::kMillisecond)->UseManualTime();
}

// An opaque ellipse filling a centred box of `percent` of the frame's area, anti-aliased by
// 4 x 4 supersampling, written once as a PNG sequence of one frame.
std::string ellipseFrames(int w, int h, int percent)
{
    const fs::path dir = fs::temp_directory_path() / ("kage_bench_cover" + std::to_string(percent));
    if (!fs::exists(dir / "walk.0001.png")) {
        fs::create_directories(dir);
        const double f = std::sqrt(percent / 100.0);
        const int bw = std::max(2, int(w * f)), bh = std::max(2, int(h * f));
        const Box2i box{(w - bw) / 2, (h - bh) / 2, (w - bw) / 2 + bw, (h - bh) / 2 + bh};
        Image img(Box2i{0, 0, w, h}, box);
        const double cx = (box.x0 + box.x1) / 2.0, cy = (box.y0 + box.y1) / 2.0, rx = bw / 2.0, ry = bh / 2.0;
        for (int y = box.y0; y < box.y1; ++y)
            for (int x = box.x0; x < box.x1; ++x) {
                int in = 0;
                for (int sy = 0; sy < 4; ++sy)
                    for (int sx = 0; sx < 4; ++sx) {
                        const double dx = (x + (sx + 0.5) / 4 - cx) / rx, dy = (y + (sy + 0.5) / 4 - cy) / ry;
                        in += dx * dx + dy * dy <= 1;
                    }
                float* p = img.pixel(x, y);
                p[0] = p[1] = p[2] = p[3] = in / 16.0f;
            }
        writeImage((dir / "walk.0001.png").string(), {{"", &img}});
    }
    return dir.string();
}

void coverage(benchmark::State& state)
{
    const int w = 1920, h = 1080, percent = int(state.range(0));
    const std::string text = R"({"kage": 1, "nodes": {
  "character": {"type": "Read", "params": {"file": ")" + ellipseFrames(w, h, percent) + R"(/walk.####.png"}},
  "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
             "params": {"blur_sigma": 2.0, "simplify_sigma": 1.5, "light_elevation": 60}}
}})";
    Graph graph = parseGraph(text, "bench.kage", Registry::global());
    Cache cache;
    ExecGraph exec = compile(graph, Registry::global());
    const Source shadow = *exec.resolve("shadow");
    Evaluator(exec, cache).pullImage(shadow, 1, 0);
    double value = 0;
    for (auto _ : state) {
        state.PauseTiming();
        value += 1;
        applySet(graph, Registry::global(), "shadow.light_azimuth=" + std::to_string(20 + std::fmod(value, 40.0) + value * 1e-6));
        exec = compile(graph, Registry::global());
        state.ResumeTiming();
        Evaluator eval(exec, cache);
        benchmark::DoNotOptimize(eval.pullImage(shadow, 1, 0));
    }
    const ImagePtr out = Evaluator(exec, cache).pullImage(shadow, 1, 0);
    state.counters["coverage_percent"] = percent;
    state.counters["shadow_window_percent"] = 100.0 * double(out->dataWindow().area()) / (double(w) * h);
}

} // namespace

BENCHMARK(coverage)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(interactive, light_azimuth, std::string("light_azimuth"))->Apply(sizes);
BENCHMARK_CAPTURE(interactive, ground_row, std::string("ground_row"))->Apply(sizes);
BENCHMARK_CAPTURE(interactive, blur_sigma, std::string("blur_sigma"))->Apply(sizes);
BENCHMARK_CAPTURE(interactive, wall_distance, std::string("wall_distance"))->Apply(sizes);
BENCHMARK_CAPTURE(interactive, boundary_width, std::string("boundary_width"))->Apply(sizes);
BENCHMARK_CAPTURE(interactive, local_blur_region1_sigma, std::string("local_blur_region1_sigma"))->Apply(sizes);
BENCHMARK_CAPTURE(interactive, lattice_point_0_3, std::string("lattice_point_0_3"))->Apply(sizes);
BENCHMARK_CAPTURE(interactive, light_azimuth_proxy, std::string("light_azimuth"))->Apply(proxies);
BENCHMARK_CAPTURE(interactive, light_azimuth_threads, std::string("light_azimuth"))->Apply(threads);
BENCHMARK(viewer)
    ->Args({1920, 1080, 0})->Args({3840, 2160, 0})->Args({7680, 4320, 0})->Args({3840, 2160, 1})->Args({7680, 4320, 1})
    ->ArgNames({"w", "h", "one_to_one"})->Iterations(200)->Unit(benchmark::kMillisecond)->UseManualTime();
BENCHMARK(pan)->Args({1280, 720})->Args({1920, 1080})->ArgNames({"w", "h"})->Iterations(1)->Unit(benchmark::kMillisecond)->UseManualTime();
BENCHMARK(multiplane_light)->Args({1280, 720})->Args({1920, 1080})->ArgNames({"w", "h"})->Iterations(40)->Unit(benchmark::kMillisecond)->UseManualTime();

BENCHMARK_MAIN();
