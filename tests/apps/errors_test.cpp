// The catalogue of bad inputs, end to end: every case runs the kage binary on one bad graph,
// image, output or argument and checks that it gives one clear error naming what is wrong and
// where, the documented exit code (2 a graph or usage error, 1 a frame that failed), never a crash
// and never a partial output file. docs/errors.md lists every case with the message it gives; each
// case checks that its entry there is current. To regenerate the document after changing a
// message:
//
//   KAGE_UPDATE_ERRORS_DOC=1 build/release/tests/apps_errors_test
#include <OpenImageIO/imageio.h>

#include "tests/apps/kage_process.h"

#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <thread>
#include <tuple>

#include <sys/stat.h>

using namespace kage_test;

namespace {

// ---- Crafted files ------------------------------------------------------------------------------

uint32_t crc32(const std::string& bytes)
{
    uint32_t c = 0xffffffffu;
    for (unsigned char b : bytes) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}

std::string be32(uint32_t v) { return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; }
std::string le16(uint16_t v) { return {char(v), char(v >> 8)}; }
std::string le32(uint32_t v) { return {char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; }

std::string pngChunk(const std::string& type, const std::string& data) { return be32(uint32_t(data.size())) + type + data + be32(crc32(type + data)); }

// A PNG whose header (with valid checksums) claims width x height RGBA pixels, followed by a
// few bytes of compressed data: far fewer than the header promises.
std::string craftedPng(uint32_t width, uint32_t height)
{
    const std::string ihdr = be32(width) + be32(height) + std::string("\x08\x06\x00\x00\x00", 5);
    const std::string idat("\x78\x9c\x63\x60\x00\x00\x00\x02\x00\x01", 10);  // zlib of one zero byte
    return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", idat) + pngChunk("IEND", "");
}

// A valid 8 x 6 PNG header followed by a text chunk whose length field claims 2 GB.
std::string pngWithHugeChunk()
{
    const std::string ihdr = be32(8) + be32(6) + std::string("\x08\x06\x00\x00\x00", 5);
    return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + be32(0x78000000u) + "tEXtComment\0kage";
}

// An OpenEXR header whose first attribute, a string, claims 1.75 GB.
std::string exrWithHugeAttribute()
{
    return std::string("\x76\x2f\x31\x01\x02\x00\x00\x00", 8) + std::string("comments\0string\0", 16) + le32(0x70000000u) + "a few bytes";
}

// A little-endian TIFF whose one directory claims width x height 8-bit grey pixels in one
// uncompressed strip of 16 bytes.
// An 8-bit grey TIFF of `width` x `height` pixels over 16 bytes of data: one strip of
// `rowsPerStrip` rows (0: the height), or with `tile`, one tile of tile x tile pixels; TIFF
// compression 1 (none: libtiff then cuts the strip into rows itself) or 8 (deflate).
std::string craftedTiff(uint32_t width, uint32_t height, uint32_t rowsPerStrip = 0, uint32_t tile = 0, uint16_t compression = 1)
{
    struct Entry {
        uint16_t tag, type;
        uint32_t value;
    };
    const uint32_t rows = rowsPerStrip ? rowsPerStrip : height;
    std::vector<Entry> entries{{256, 4, width}, {257, 4, height}, {258, 3, 8}, {259, 3, 1}, {262, 3, 1}};
    entries[3].value = compression;
    if (tile)
        entries.insert(entries.end(), {{277, 3, 1}, {322, 4, tile}, {323, 4, tile}, {324, 4, 0}, {325, 4, 16}});
    else
        entries.insert(entries.end(), {{273, 4, 0}, {277, 3, 1}, {278, 4, rows}, {279, 4, 16}});
    const uint32_t ifd = 8, data = ifd + 2 + 12 * uint32_t(entries.size()) + 4;
    std::string t = "II" + le16(42) + le32(ifd) + le16(uint16_t(entries.size()));
    for (Entry e : entries) {
        if (e.tag == 273 || e.tag == 324) e.value = data;
        t += le16(e.tag) + le16(e.type) + le32(1) + (e.type == 3 ? le16(uint16_t(e.value)) + le16(0) : le32(e.value));
    }
    return t + le32(0) + std::string(16, '\x80');
}

void writeImageFile(const fs::path& p, int w, int h)
{
    auto out = OIIO::ImageOutput::create(p.string());
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(w, h, 4, p.extension() == ".exr" ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
    std::vector<float> px(size_t(w) * h * 4);
    for (size_t i = 0; i < px.size(); ++i) px[i] = float((i * 37) % 101) / 100.0f;
    ASSERT_TRUE(out->open(p.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    ASSERT_TRUE(out->close());
}

// A multi-part OpenEXR of 64 x 48 pixels, a part per name, channels "<name>.R" ... as kage's
// Write makes them.
void writeLayersFile(const fs::path& p, const std::vector<std::string>& names)
{
    std::vector<OIIO::ImageSpec> specs;
    for (const std::string& n : names) {
        specs.emplace_back(64, 48, 4, OIIO::TypeDesc::HALF);
        specs.back().channelnames = {n + ".R", n + ".G", n + ".B", n + ".A"};
        specs.back().attribute("name", n);
    }
    std::vector<float> px(64 * 48 * 4, 0.5f);
    auto out = OIIO::ImageOutput::create(p.string());
    ASSERT_TRUE(out && out->open(p.string(), int(specs.size()), specs.data()));
    for (size_t i = 0; i < specs.size(); ++i) {
        if (i > 0) {
            ASSERT_TRUE(out->open(p.string(), specs[i], OIIO::ImageOutput::AppendSubimage));
        }
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    }
    ASSERT_TRUE(out->close());
}

// ---- Hostile documents, too large to write out in a case ----------------------------------------

// A graph whose node's "ui" holds arrays nested `depth` deep.
std::string deeplyNested(int depth)
{
    return R"({"kage": 1, "nodes": {"c": {"type": "Constant", "ui": )" + std::string(size_t(depth), '[') + std::string(size_t(depth), ']') + "}}}\n";
}

// A Constant, then `length` - 1 Inverts each fed by the one before, and a Write.
std::string chainOf(int length)
{
    std::string nodes = R"("n0": {"type": "Constant", "params": {"width": 8, "height": 8}})";
    for (int i = 1; i < length; ++i)
        nodes += ", \"n" + std::to_string(i) + "\": {\"type\": \"Invert\", \"inputs\": {\"in\": \"n" + std::to_string(i - 1) + "\"}}";
    return "{\"kage\": 1, \"nodes\": {" + nodes + R"(, "write": {"type": "Write", "inputs": {"in": "n)" + std::to_string(length - 1) +
           R"("}, "params": {"file": "out.####.png"}}}})" + "\n";
}

// Group files e0.kage ... e<levels-1>.kage: each but the last instances the next `copies` times
// in a row; the last holds one Invert.
void writeExpandingGroups(const fs::path& d, int levels, int copies)
{
    for (int l = 0; l < levels; ++l) {
        std::string nodes, from;
        if (l == levels - 1) {
            nodes = R"("x": {"type": "Invert", "inputs": {"in": "@in"}})";
            from = "x";
        } else {
            std::string previous = "@in";
            for (int i = 0; i < copies; ++i) {
                const std::string name = "g" + std::to_string(i);
                nodes += std::string(i ? ", " : "") + "\"" + name + R"(": {"type": "Group", "file": "e)" + std::to_string(l + 1) +
                         R"(.kage", "inputs": {"in": ")" + previous + "\"}}";
                previous = name;
            }
            from = previous;
        }
        std::ofstream(d / ("e" + std::to_string(l) + ".kage"))
            << R"({"kage": 1, "group": {"inputs": [{"name": "in"}], "outputs": [{"name": "out", "from": ")" << from << R"("}]}, "nodes": {)" << nodes << "}}\n";
    }
}

// ---- The shared material: three 64 x 48 frames and small files of each format --------------------

fs::path shared()
{
    static fs::path dir;
    static std::once_flag once;
    std::call_once(once, [] {
        dir = scratch("kage_errors_shared");
        const std::string gen = std::string(KAGE_MAKE_CHARACTER) + " " + (dir / "frames").string() + " --frames 3 --width 64 --height 48 > /dev/null";
        if (std::system(gen.c_str()) != 0) ADD_FAILURE() << gen;
        writeImageFile(dir / "real.png", 64, 48);
        writeImageFile(dir / "real.tif", 64, 48);
        writeImageFile(dir / "real.exr", 64, 48);
    });
    return dir;
}

// Removes the shared folder once every test has run.
class SharedCleanup : public ::testing::Environment {
public:
    void TearDown() override
    {
        if (!::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(shared());
    }
};
const auto* const sharedCleanup = ::testing::AddGlobalTestEnvironment(new SharedCleanup);

bool canUnshare()
{
    static const bool ok = std::system("unshare -m true > /dev/null 2>&1") == 0;
    return ok;
}

// ---- The catalogue --------------------------------------------------------------------------------

struct Case {
    std::string id;
    std::string what;  // the bad input, as docs/errors.md describes it
    std::string args;  // kage's arguments; $D is the case's folder, $S the shared one
    int code;
    std::vector<std::string> mentions;          // each must be in what kage prints on stderr
    std::map<std::string, std::string> files;   // written into $D first (names and contents with $D, $S)
    std::string prefix = "";                    // shell commands before kage ("ulimit -f 64;")
    int outputs = 0;                            // complete images expected in $D/out afterwards
    std::function<void(const fs::path& d)> setup = {};
    std::function<void(const fs::path& d)> check = {};
    bool unshare = false;                       // runs in a private mount namespace (for a tmpfs)
    std::string listing = "";                   // with unshare: the folder on the tmpfs, listed afterwards
};

std::string graph(const std::string& nodes) { return "{\"kage\": 1, \"nodes\": {" + nodes + "}}\n"; }

// Every case's folder has frames/, a link to the shared frames, so that graphs name them by a
// relative path and the columns in messages do not depend on where the test runs.
const std::string plate = R"("plate": {"type": "Read", "params": {"file": "frames/walk.####.png"}})";
std::string writeFrom(const std::string& from, const std::string& file = "out.####.png", const std::string& extra = "")
{
    return R"("write": {"type": "Write", "inputs": {"in": ")" + from + R"("}, "params": {"file": ")" + file + "\"" + extra + "}}";
}
std::string blurWith(const std::string& sigma) { return R"("blur": {"type": "Blur", "inputs": {"in": "plate"}, "params": {"sigma": )" + sigma + "}}"; }
std::string shadowWith(const std::string& params)
{
    return R"("shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "plate"}, "params": {)" + params + "}}";
}
const std::string good = graph(plate + ", " + blurWith("1") + ", " + writeFrom("blur"));
const std::string render1 = "render $D/g.kage --frames 1 --output-dir $D/out";

std::string groupFile(const std::string& innerNode)
{
    return R"({"kage": 1, "group": {"outputs": [{"name": "out", "from": "inner"}]}, "nodes": {"inner": )" + innerNode + "}}\n";
}

std::vector<Case> catalogue()
{
    std::vector<Case> c;
    // -- The graph file: syntax and format version
    c.push_back({"json-malformed", "malformed JSON: a comma before a closing brace", render1, 2, {"g.kage:1:", "malformed JSON"},
                 {{"g.kage", R"({"kage": 1, "nodes": {"a": {"type": "Blur",}}})"}}});
    c.push_back({"json-truncated", "a graph file cut off half-way", render1, 2, {"g.kage:", "malformed JSON"}, {{"g.kage", good.substr(0, good.size() / 2)}}});
    c.push_back({"json-empty", "an empty graph file", render1, 2, {"g.kage:1:1", "malformed JSON"}, {{"g.kage", ""}}});
    c.push_back({"json-binary", "binary junk instead of a graph", render1, 2, {"g.kage:1:1", "malformed JSON"}, {{"g.kage", std::string("\x00\xff\xfe\x01junk", 8)}}});
    c.push_back({"json-not-object", "a JSON array instead of an object", render1, 2, {"g.kage:1:1", "a graph file is a JSON object"}, {{"g.kage", "[1, 2, 3]"}}});
    c.push_back({"version-missing", "no \"kage\" format version", render1, 2, {"g.kage:1:1", "missing \"kage\""}, {{"g.kage", R"({"nodes": {}})"}}});
    c.push_back({"version-newer", "a format version newer than this kage", render1, 2, {"g.kage:1:2", "format version 2 is newer than this kage reads (1)"},
                 {{"g.kage", R"({"kage": 2, "nodes": {}})"}}});
    c.push_back({"version-zero", "format version 0", render1, 2, {"g.kage:1:2", "format version 0 does not exist"}, {{"g.kage", R"({"kage": 0, "nodes": {}})"}}});
    c.push_back({"version-not-number", "the format version as a string", render1, 2, {"g.kage:1:2", "a whole number"}, {{"g.kage", R"({"kage": "1", "nodes": {}})"}}});
    c.push_back({"unknown-section", "a misspelt top-level section", render1, 2, {"g.kage:1:", "unknown section 'node'", "did you mean 'nodes'"},
                 {{"g.kage", R"({"kage": 1, "node": {}, "nodes": {}})"}}});
    c.push_back({"settings-frames", "a bad frame list in the graph's settings", render1, 2, {"g.kage:1:", "setting 'frames'", "'1-x'"},
                 {{"g.kage", R"({"kage": 1, "settings": {"frames": "1-x"}, "nodes": {}})"}}});
    // -- Nodes, parameters and values
    c.push_back({"unknown-node-type", "an unknown node type", render1, 2, {"g.kage:1:", "node 'blur': unknown node type 'Blurr'", "did you mean 'Blur'"},
                 {{"g.kage", graph(plate + R"(, "blur": {"type": "Blurr", "inputs": {"in": "plate"}}, )" + writeFrom("blur"))}}});
    c.push_back({"unknown-parameter", "an unknown parameter", render1, 2, {"g.kage:1:", "node 'blur': unknown parameter 'sigm'", "did you mean 'sigma'"},
                 {{"g.kage", graph(plate + R"(, "blur": {"type": "Blur", "inputs": {"in": "plate"}, "params": {"sigm": 2}}, )" + writeFrom("blur"))}}});
    c.push_back({"unknown-field", "an unknown field in a node", render1, 2, {"g.kage:1:", "node 'blur': unknown field 'parms'", "did you mean 'params'"},
                 {{"g.kage", graph(plate + R"(, "blur": {"type": "Blur", "inputs": {"in": "plate"}, "parms": {}}, )" + writeFrom("blur"))}}});
    c.push_back({"bad-node-name", "a node name with a space", render1, 2, {"g.kage:1:", "node name 'my blur' may hold only"},
                 {{"g.kage", graph(plate + R"(, "my blur": {"type": "Blur", "inputs": {"in": "plate"}})")}}});
    c.push_back({"wrong-type", "a string where a number goes", render1, 2, {"g.kage:1:", "parameter 'sigma' expects a float, got \"big\""},
                 {{"g.kage", graph(plate + ", " + blurWith("\"big\"") + ", " + writeFrom("blur"))}}});
    c.push_back({"wrong-vector-length", "a colour of two numbers", render1, 2, {"g.kage:1:", "parameter 'color' expects a color of 3 numbers"},
                 {{"g.kage", graph(R"("bg": {"type": "Constant", "params": {"color": [1, 2]}}, )" + writeFrom("bg"))}}});
    c.push_back({"unknown-enum", "an operation that does not exist", render1, 2, {"g.kage:1:", "parameter 'operation' \"overlay\" is not one of over under multiply screen plus"},
                 {{"g.kage", graph(plate + R"(, "comp": {"type": "Composite", "inputs": {"A": "plate", "B": "plate"}, "params": {"operation": "overlay"}}, )" + writeFrom("comp"))}}});
    c.push_back({"negative-sigma", "a negative blur sigma", render1, 2, {"g.kage:1:", "node 'blur': parameter 'sigma' -1 is out of range [0, 1000]"},
                 {{"g.kage", graph(plate + ", " + blurWith("-1") + ", " + writeFrom("blur"))}}});
    c.push_back({"huge-sigma", "a blur sigma of 1e9", render1, 2, {"g.kage:1:", "parameter 'sigma' 1e+09 is out of range [0, 1000]"},
                 {{"g.kage", graph(plate + ", " + blurWith("1e9") + ", " + writeFrom("blur"))}}});
    c.push_back({"infinite-number", "a number too large for a double (1e999)", render1, 2, {"g.kage:1:", "malformed JSON", "1e999"},
                 {{"g.kage", graph(plate + ", " + blurWith("1e999") + ", " + writeFrom("blur"))}}});
    c.push_back({"infinite-string", "\"inf\" for a parameter that takes no infinity", render1, 2, {"g.kage:1:", "parameter 'sigma' expects a float, got \"inf\""},
                 {{"g.kage", graph(plate + ", " + blurWith("\"inf\"") + ", " + writeFrom("blur"))}}});
    c.push_back({"nan-literal", "NaN in a graph file (JSON has no NaN)", render1, 2, {"g.kage:1:", "malformed JSON"},
                 {{"g.kage", graph(plate + ", " + blurWith("NaN") + ", " + writeFrom("blur"))}}});
    c.push_back({"map-resolution-zero", "a shadow map_resolution of 0", render1, 2, {"g.kage:1:", "node 'shadow': parameter 'map_resolution' 0 is out of range [16, 16384]"},
                 {{"g.kage", graph(plate + ", " + shadowWith(R"("map_resolution": 0)") + ", " + writeFrom("shadow"))}}});
    c.push_back({"map-resolution-huge", "a shadow map_resolution of 1e9", render1, 2, {"g.kage:1:", "parameter 'map_resolution' 1e+09 is out of range [16, 16384]"},
                 {{"g.kage", graph(plate + ", " + shadowWith(R"("map_resolution": 1e9)") + ", " + writeFrom("shadow"))}}});
    c.push_back({"map-resolution-large", "a shadow map_resolution of 100000", render1, 2, {"g.kage:1:", "parameter 'map_resolution' 100000 is out of range [16, 16384]"},
                 {{"g.kage", graph(plate + ", " + shadowWith(R"("map_resolution": 100000)") + ", " + writeFrom("shadow"))}}});
    c.push_back({"fractional-int", "a fractional value for a whole-number parameter", render1, 2, {"g.kage:1:", "parameter 'map_resolution' must be a whole number"},
                 {{"g.kage", graph(plate + ", " + shadowWith(R"("map_resolution": 2048.5)") + ", " + writeFrom("shadow"))}}});
    c.push_back({"declination-range", "a ground declination of 200 degrees", render1, 2, {"g.kage:1:", "parameter 'declination' 200 is out of range [0, 180]"},
                 {{"g.kage", graph(plate + ", " + shadowWith(R"("declination": 200)") + ", " + writeFrom("shadow"))}}});
    c.push_back({"overhead-lights-odd", "an odd number of overhead virtual lights", render1, 2, {"g.kage:1:", "parameter 'overhead_lights'", "even"},
                 {{"g.kage", graph(plate + ", " + shadowWith(R"("overhead_lights": 3)") + ", " + writeFrom("shadow"))}}});
    c.push_back({"overhead-lights-keyed-odd", "overhead lights keyed from 2 to 4, odd between the keys", "render $D/g.kage --frames 2 --output-dir $D/out", 1,
                 {"node 'shadow/project' at frame 2: parameter 'overhead_lights' must be even, not 3"},
                 {{"g.kage", graph(plate + ", " + shadowWith(R"("overhead": "on", "overhead_lights": {"keys": [[1, 2], [3, 4]]})") + ", " + writeFrom("shadow"))}}});
    c.push_back({"keys-out-of-order", "keys not in increasing frame order", render1, 2, {"g.kage:1:", "keys must be in increasing frame order"},
                 {{"g.kage", graph(plate + ", " + blurWith(R"({"keys": [[5, 1], [1, 2]]})") + ", " + writeFrom("blur"))}}});
    c.push_back({"key-out-of-range", "a key outside the parameter's range", render1, 2, {"g.kage:1:", "key at frame 10: -5 is out of range [0, 1000]"},
                 {{"g.kage", graph(plate + ", " + blurWith(R"({"keys": [[1, 0], [10, -5]]})") + ", " + writeFrom("blur"))}}});
    c.push_back({"key-interpolation", "an unknown interpolation", render1, 2, {"g.kage:1:", "interpolation \"cubic\" is not one of constant linear smooth spline"},
                 {{"g.kage", graph(plate + ", " + blurWith(R"({"keys": [[1, 0, "cubic"], [10, 5]]})") + ", " + writeFrom("blur"))}}});
    c.push_back({"keyed-string", "keys on a string parameter", render1, 2, {"g.kage:1:", "a path parameter cannot be keyed"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": {"keys": [[1, 0]]}}}, )" + writeFrom("plate"))}}});
    // -- Links, cycles and groups
    c.push_back({"self-link", "a node linked to itself", render1, 2, {"g.kage:1:", "node 'blur': input 'in' links to the node itself"},
                 {{"g.kage", graph(R"("blur": {"type": "Blur", "inputs": {"in": "blur"}}, )" + writeFrom("blur"))}}});
    c.push_back({"cycle", "a cycle of two nodes", render1, 2, {"cycle: ", "a <- b <- a"},
                 {{"g.kage", graph(R"("a": {"type": "Blur", "inputs": {"in": "b"}}, "b": {"type": "Blur", "inputs": {"in": "a"}}, )" + writeFrom("a"))}}});
    c.push_back({"missing-link", "an input linked to a node that does not exist", render1, 2, {"g.kage:1:", "input 'in' links to missing node 'plat'", "did you mean 'plate'"},
                 {{"g.kage", graph(plate + R"(, "blur": {"type": "Blur", "inputs": {"in": "plat"}}, )" + writeFrom("blur"))}}});
    c.push_back({"unknown-input", "an input port that does not exist", render1, 2, {"g.kage:1:", "node 'blur': unknown input 'input'"},
                 {{"g.kage", graph(plate + R"(, "blur": {"type": "Blur", "inputs": {"input": "plate"}}, )" + writeFrom("blur"))}}});
    c.push_back({"required-input", "a required input left unconnected", render1, 2, {"node 'blur': required input 'in' is not connected"},
                 {{"g.kage", graph(R"("blur": {"type": "Blur"}, )" + writeFrom("blur"))}}});
    c.push_back({"group-missing", "a group file that does not exist", render1, 2, {"g.kage:1:", "group node 'shadow': group file 'nosuch.kage' not found (looked in"},
                 {{"g.kage", graph(plate + R"(, "shadow": {"type": "Group", "file": "nosuch.kage", "inputs": {"source": "plate"}}, )" + writeFrom("shadow"))}}});
    c.push_back({"group-includes-itself", "a group file that instantiates itself", render1, 2, {"self.kage' includes itself"},
                 {{"g.kage", graph(R"("g": {"type": "Group", "file": "self.kage"}, )" + writeFrom("g"))},
                  {"self.kage", groupFile(R"({"type": "Group", "file": "self.kage"})")}}});
    c.push_back({"group-cycle", "two group files that instantiate each other", render1, 2, {"a.kage' includes itself", "b.kage"},
                 {{"g.kage", graph(R"("g": {"type": "Group", "file": "a.kage"}, )" + writeFrom("g"))},
                  {"a.kage", groupFile(R"({"type": "Group", "file": "b.kage"})")},
                  {"b.kage", groupFile(R"({"type": "Group", "file": "a.kage"})")}}});
    c.push_back({"group-not-a-group", "a Group node whose file is a plain graph", render1, 2, {"plain.kage' is a graph, not a group"},
                 {{"g.kage", graph(R"("g": {"type": "Group", "file": "plain.kage"}, )" + writeFrom("g"))}, {"plain.kage", good}}});
    c.push_back({"group-malformed", "a group file with a JSON error", render1, 2, {"g.kage:1:", "group node 'g'", "broken.kage:1:", "malformed JSON"},
                 {{"g.kage", graph(R"("g": {"type": "Group", "file": "broken.kage"}, )" + writeFrom("g"))}, {"broken.kage", "{\"kage\": 1, \"nodes\": "}}});
    c.push_back({"no-write", "a graph with nothing to render", render1, 2, {"g.kage: the graph has no Write node"}, {{"g.kage", graph(plate)}}});
    c.push_back({"render-a-group", "a group definition rendered as if it were a shot", "render $SRC/nodes/shadow.kage --frames 1 --output-dir $D/out", 2,
                 {"node 'simplify': required input 'in' links to group input '@source' outside a group"}, {}});
    c.push_back({"graph-missing", "a graph file that does not exist", "render $D/nosuch.kage", 2, {"nosuch.kage: cannot open graph file: no such file"}, {}});
    c.push_back({"graph-is-folder", "a folder given as the graph", "render $D", 2, {": cannot open graph file: it is a folder"}, {}});
    c.push_back({"graph-is-device", "a device given as the graph (it would never end)", "render /dev/zero", 2, {"/dev/zero: cannot open graph file: not a regular file"}, {}});
    // -- What grows has a limit (graph/limits.h)
    c.push_back({"json-too-deep", "a node's \"ui\" nested 100000 levels deep", render1, 2, {"g.kage:1:", "nested more than 100 levels deep"}, {}, "", 0,
                 [](const fs::path& d) { std::ofstream(d / "g.kage") << deeplyNested(100000); }});
    c.push_back({"set-too-deep", "a --set value nested 101 levels deep", "render $D/g.kage --set 'blur.sigma=" + std::string(101, '[') + std::string(101, ']') + "'", 2,
                 {"--set blur.sigma: nested more than 100 levels deep"}, {{"g.kage", good}}});
    c.push_back({"chain-too-long", "a chain of 150000 nodes", render1, 2, {"ends a chain of inputs 1001 nodes long", "a chain may be at most 1000 nodes long"}, {}, "", 0,
                 [](const fs::path& d) { std::ofstream(d / "g.kage") << chainOf(150000); }});
    c.push_back({"groups-expand-too-far", "nine group files, each instancing the next ten times (10^8 nodes)", render1, 2,
                 {"the groups expand to more than 1000000 nodes", "group node 'g' (e0.kage, 100000000 nodes) > 'g0' (e1.kage, 10000000 nodes)", "'g0' (e8.kage, 1 node)"},
                 {{"g.kage", graph(plate + R"(, "g": {"type": "Group", "file": "e0.kage", "inputs": {"in": "plate"}}, )" + writeFrom("g"))}}, "", 0,
                 [](const fs::path& d) { writeExpandingGroups(d, 9, 10); }});
    c.push_back({"groups-too-deep", "group files nested 40 deep", render1, 2, {"g.kage:1:", "group node 'g': group files nested more than 32 deep (e0.kage > e1.kage >"},
                 {{"g.kage", graph(plate + R"(, "g": {"type": "Group", "file": "e0.kage", "inputs": {"in": "plate"}}, )" + writeFrom("g"))}}, "", 0,
                 [](const fs::path& d) { writeExpandingGroups(d, 40, 1); }});
    c.push_back({"group-port-cycle", "two groups that pass their input through, each fed by the other", render1, 2, {"cycle through group ports: ", "a.in <- b.out <- b.in"},
                 {{"g.kage", graph(R"("a": {"type": "Group", "file": "pass.kage", "inputs": {"in": "b"}}, "b": {"type": "Group", "file": "pass.kage", "inputs": {"in": "a"}}, )" + writeFrom("a"))},
                  {"pass.kage", R"({"kage": 1, "group": {"inputs": [{"name": "in"}], "outputs": [{"name": "out", "from": "@in"}]}, "nodes": {}})"}}});
    const std::string strayRead = graph(R"("plate": {"type": "Read", "params": {"file": "seq/walk.####.png"}}, )" + writeFrom("plate"));
    const auto strayFile = [](const std::string& name) {
        return [name](const fs::path& d) {
            fs::copy(shared() / "frames", d / "seq");
            fs::copy_file(shared() / "frames" / "walk.0001.png", d / "seq" / name);
        };
    };
    c.push_back({"frames-stray-file", "no --frames, and a stray file numbered 2147483000 beside the sequence", "render $D/g.kage --output-dir $D/out", 2,
                 {"node 'plate' (its frame range): the sequence's folder", "seq holds walk.2147483000.png, numbered beyond the frames kage renders (frames run from -100000000 to 100000000)"},
                 {{"g.kage", strayRead}}, "", 0, strayFile("walk.2147483000.png")});
    c.push_back({"frames-stray-digits", "no --frames, and a stray file whose number has more digits than an int holds", "render $D/g.kage --output-dir $D/out", 2,
                 {"node 'plate' (its frame range):", "holds walk.99999999999.png, numbered beyond the frames kage renders"}, {{"g.kage", strayRead}}, "", 0,
                 strayFile("walk.99999999999.png")});
    c.push_back({"frames-stray-far", "no --frames, and a stray file numbered 99999999 beside frames 1-3", "render $D/g.kage --output-dir $D/out", 2,
                 {"node 'plate' (its frame range): the sequence runs from walk.0001.png to walk.99999999.png, more than 1000000 frames"}, {{"g.kage", strayRead}}, "", 0,
                 strayFile("walk.99999999.png")});
    c.push_back({"frames-beyond-limit", "--frames 2147483000", "render $D/g.kage --frames 2147483000", 2, {"'2147483000' is beyond the frames kage renders (frames run from -100000000 to 100000000)"},
                 {{"g.kage", good}}});
    std::string offsets = plate;
    for (int i = 0; i < 101; ++i)
        offsets += ", \"t" + std::to_string(i) + R"(": {"type": "TimeOffset", "inputs": {"in": ")" + (i ? "t" + std::to_string(i - 1) : std::string("plate")) + R"("}, "params": {"offset": 1000000}})";
    c.push_back({"time-offsets-overflow", "no --frames, and 101 TimeOffsets of 1000000 frames each after the sequence", "render $D/g.kage --output-dir $D/out", 2,
                 {"node 't99' (its frame range): the input's first frame plus offset, 100000001, is beyond the frames kage renders"},
                 {{"g.kage", graph(offsets + ", " + writeFrom("t100"))}}});
    c.push_back({"read-offset-beyond", "a Read's frame_offset taking frame 99999999 past the limit", "render $D/g.kage --frames 99999999 --output-dir $D/out", 1,
                 {"node 'plate' at frame 99999999: the file's frame (the frame plus frame_offset), 100999999, is beyond the frames kage renders"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "frames/walk.####.png", "frame_offset": 1000000}}, )" + writeFrom("plate"))}}});
    c.push_back({"key-frame-beyond", "a key at frame 1e12", render1, 2, {"g.kage:1:", "key at frame 1000000000000 is beyond the frames kage renders"},
                 {{"g.kage", graph(plate + ", " + blurWith(R"({"keys": [[1, 0], [1e12, 5]]})") + ", " + writeFrom("blur"))}}});
    c.push_back({"out-of-memory", "a 16384 x 16384 blur under a 2 GB address-space limit (ulimit -v)", render1, 1,
                 {"node 'c' at frame 1: out of memory computing its result over 16408 x 16408 pixels"},
                 {{"g.kage", graph(R"("c": {"type": "Constant", "params": {"width": 16384, "height": 16384}}, "blur": {"type": "Blur", "inputs": {"in": "c"}, "params": {"sigma": 3}}, )" + writeFrom("blur", "out.####.exr"))}},
                 "ulimit -v 2000000;"});
    // -- Messages that say what is true
    c.push_back({"nodes-not-object", "\"nodes\" as an empty list", render1, 2, {"g.kage:1:", "\"nodes\" is an object of nodes by name, not []"}, {{"g.kage", R"({"kage": 1, "nodes": []})"}}});
    c.push_back({"duplicate-node", "two nodes of the same name", render1, 2, {"g.kage:1:", "node 'blur' is defined twice"},
                 {{"g.kage", graph(plate + ", " + blurWith("1") + ", " + writeFrom("blur") + R"(, "blur": {"type": "Invert"})")}}});
    c.push_back({"duplicate-key", "a parameter given twice", render1, 2, {"g.kage:1:", "key 'sigma' is given twice in \"params\""},
                 {{"g.kage", graph(plate + R"(, "blur": {"type": "Blur", "inputs": {"in": "plate"}, "params": {"sigma": 1, "sigma": 2}}, )" + writeFrom("blur"))}}});
    c.push_back({"group-is-folder", "a folder where a group file goes", render1, 2, {"g.kage:1:", "group node 'g': group file", "sub.kage' is a folder"},
                 {{"g.kage", graph(plate + R"(, "g": {"type": "Group", "file": "sub.kage", "inputs": {"in": "plate"}}, )" + writeFrom("g"))}}, "", 0,
                 [](const fs::path& d) { fs::create_directories(d / "sub.kage"); }});
    c.push_back({"group-is-fifo", "a named pipe where a group file goes (it would block)", render1, 2, {"g.kage:1:", "pipe.kage' is not a regular file (a pipe or a device)"},
                 {{"g.kage", graph(plate + R"(, "g": {"type": "Group", "file": "pipe.kage", "inputs": {"in": "plate"}}, )" + writeFrom("g"))}}, "", 0,
                 [](const fs::path& d) { ::mkfifo((d / "pipe.kage").c_str(), 0644); }});
    c.push_back({"node-name-non-ascii", "a node name with a non-ASCII letter", render1, 2, {"g.kage:1:", "node name 'bl\u00fcte' may hold only ASCII letters and digits, '_' and '-'"},
                 {{"g.kage", graph(plate + R"(, "bl\u00fcte": {"type": "Invert", "inputs": {"in": "plate"}})")}}});
    c.push_back({"frame-printed-whole", "a missing frame numbered 1234567", "render $D/g.kage --frames 1234567 --output-dir $D/out", 1,
                 {"node 'plate' at frame 1234567: missing frame 1234567:"}, {{"g.kage", good}}});
    c.push_back({"wrong-type-int", "a string where a whole number goes", render1, 2, {"g.kage:1:", "node 'c': parameter 'width' expects an int, got \"wide\""},
                 {{"g.kage", graph(R"("c": {"type": "Constant", "params": {"width": "wide"}}, )" + writeFrom("c"))}}});
    // -- Input images
    c.push_back({"missing-frame-error", "a frame missing from a sequence (missing: error)", "render $D/g.kage --frames 1-5 --output-dir $D/out", 1,
                 {"frame 4 failed: node 'plate' at frame 4: missing frame 4:", "walk.0004.png does not exist (the sequence has 1-3; set missing to hold or black"},
                 {{"g.kage", good}}, "", 3});
    c.push_back({"missing-sequence-hold", "a sequence with no frames at all (missing: hold)", render1, 1, {"node 'plate' at frame 1: missing frame 1:", "none/walk.0001.png does not exist"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "$D/none/walk.####.png", "missing": "hold"}}, )" + writeFrom("plate"))}}});
    c.push_back({"missing-sequence-black", "a sequence with no frames at all (missing: black)", render1, 1, {"node 'plate' at frame 1: missing frame 1:", "none/walk.0001.png does not exist"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "$D/none/walk.####.png", "missing": "black"}}, )" + writeFrom("plate"))}}});
    c.push_back({"missing-image", "a single image that does not exist", render1, 1, {"node 'plate' at frame 1:", "nosuch.png: cannot read image: no such file"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "nosuch.png"}}, )" + writeFrom("plate"))}}});
    const std::string readBad = graph(R"("plate": {"type": "Read", "params": {"file": "bad.png"}}, )" + writeFrom("plate"));
    c.push_back({"image-garbage", "text in a file named .png", render1, 1, {"node 'plate' at frame 1:", "bad.png: cannot read image"},
                 {{"g.kage", readBad}, {"bad.png", "this is not an image, only text\n"}}});
    c.push_back({"image-empty", "an empty .png file", render1, 1, {"node 'plate' at frame 1:", "bad.png: cannot read image"}, {{"g.kage", readBad}, {"bad.png", ""}}});
    c.push_back({"image-truncated-png", "a PNG cut off after 200 bytes", render1, 1, {"node 'plate' at frame 1:", "bad.png: cannot read image"},
                 {{"g.kage", readBad}}, "", 0, [](const fs::path& d) { std::ofstream(d / "bad.png", std::ios::binary) << slurp(shared() / "real.png").substr(0, 200); }});
    // Found by fuzz_read_image: without its IEND chunk libpng reads past the end, and OpenImageIO's reader leaks.
    c.push_back({"image-png-no-iend", "a PNG cut off 7 bytes before its end, inside its IEND chunk's header", render1, 1,
                 {"node 'plate' at frame 1:", "bad.png: cannot read image: corrupt or truncated PNG: the file ends at byte", "before its IEND chunk"},
                 {{"g.kage", readBad}}, "", 0, [](const fs::path& d) {
                     const std::string t = slurp(shared() / "real.png");
                     std::ofstream(d / "bad.png", std::ios::binary) << t.substr(0, t.size() - 7);
                 }});
    const std::string readTif = graph(R"("plate": {"type": "Read", "params": {"file": "bad.tif"}}, )" + writeFrom("plate"));
    c.push_back({"image-truncated-tiff", "a TIFF cut off half-way", render1, 1, {"node 'plate' at frame 1:", "bad.tif: cannot read image"},
                 {{"g.kage", readTif}}, "", 0, [](const fs::path& d) {
                     const std::string t = slurp(shared() / "real.tif");
                     std::ofstream(d / "bad.tif", std::ios::binary) << t.substr(0, t.size() / 2);
                 }});
    const std::string readExr = graph(R"("plate": {"type": "Read", "params": {"file": "bad.exr"}}, )" + writeFrom("plate"));
    c.push_back({"image-truncated-exr", "an OpenEXR cut off half-way", render1, 1, {"node 'plate' at frame 1:", "bad.exr: cannot read image"},
                 {{"g.kage", readExr}}, "", 0, [](const fs::path& d) {
                     const std::string t = slurp(shared() / "real.exr");
                     std::ofstream(d / "bad.exr", std::ios::binary) << t.substr(0, t.size() / 2);
                 }});
    c.push_back({"image-zero-size", "a PNG whose header says 0 x 48 pixels", render1, 1, {"node 'plate' at frame 1:", "bad.png: cannot read image"},
                 {{"g.kage", readBad}, {"bad.png", craftedPng(0, 48)}}});
    c.push_back({"image-zero-size-tiff", "a TIFF whose header says 0 x 0 pixels", render1, 1, {"node 'plate' at frame 1:", "bad.tif:"},
                 {{"g.kage", readTif}, {"bad.tif", craftedTiff(0, 0)}}});
    c.push_back({"image-huge-png", "a PNG header claiming 100000 x 100000 pixels", render1, 1,
                 {"node 'plate' at frame 1:", "bad.png: image of 100000 x 100000 pixels is larger than kage reads (268435456 pixels)"},
                 {{"g.kage", readBad}, {"bad.png", craftedPng(100000, 100000)}}});
    c.push_back({"image-huge-tiff", "a TIFF header claiming 100000 x 100000 pixels", render1, 1,
                 {"node 'plate' at frame 1:", "bad.tif: image of 100000 x 100000 pixels is larger than kage reads"},
                 {{"g.kage", readTif}, {"bad.tif", craftedTiff(100000, 100000)}}});
    // Found by fuzz_read_image: OpenImageIO allocates a whole tile, or RowsPerStrip rows, whatever the image's size.
    c.push_back({"image-tiff-huge-tiles", "an 8 x 8 TIFF claiming tiles of 32768 x 32768 pixels", render1, 1,
                 {"node 'plate' at frame 1:", "bad.tif: the header claims tiles of 32768 x 32768 pixels for an image of 8 x 8"},
                 {{"g.kage", readTif}, {"bad.tif", craftedTiff(8, 8, 0, 32768)}}});
    // Found by fuzz_read_image: OpenImageIO 2.4 overruns a heap buffer decoding a tiled CMYK TIFF.
    c.push_back({"image-tiff-cmyk-tiled", "a tiled CMYK TIFF of 3 x 2 pixels", render1, 1,
                 {"node 'plate' at frame 1:", "bad.tif: cannot read image: a tiled CMYK TIFF (OpenImageIO 2.4 overruns its buffer decoding one)"},
                 {{"g.kage", readTif}}, "", 0, [](const fs::path& d) {
                     // The fuzzer's seed (tests/nodes/read_test.cpp makes it), less the byte that picks the extension.
                     std::ofstream(d / "bad.tif", std::ios::binary) << slurp(fs::path(KAGE_SOURCE_DIR) / "tests/fuzz/corpus/read_image/tiff-cmyk-tiled").substr(1);
                 }});
    c.push_back({"image-tiff-huge-strips", "a 45320 x 6 deflated TIFF claiming strips of 12064 rows", render1, 1,
                 {"node 'plate' at frame 1:", "bad.tif: the header claims strips of 12064 rows (RowsPerStrip) for an image of 6 rows"},
                 {{"g.kage", readTif}, {"bad.tif", craftedTiff(45320, 6, 12064, 0, 8)}}});
    c.push_back({"image-lying-header", "a PNG header claiming 16000 x 16000 pixels over a few bytes of data", render1, 1, {"node 'plate' at frame 1:", "bad.png: the header claims 16000 x 16000 pixels of 4 channels, but the file holds only 67 bytes: it is truncated or corrupt"},
                 {{"g.kage", readBad}, {"bad.png", craftedPng(16000, 16000)}}});
    c.push_back({"image-png-huge-chunk", "a PNG chunk whose length claims 2 GB", render1, 1,
                 {"node 'plate' at frame 1:", "bad.png: cannot read image: corrupt or truncated PNG: chunk 'tEXt' at byte 33 claims 2013265920 bytes"},
                 {{"g.kage", readBad}, {"bad.png", pngWithHugeChunk()}}});
    c.push_back({"image-exr-huge-attribute", "an OpenEXR attribute whose size claims 1.75 GB", render1, 1,
                 {"node 'plate' at frame 1:", "bad.exr: cannot read image: corrupt OpenEXR header: attribute 'comments' claims 1879048192 bytes"},
                 {{"g.kage", readExr}, {"bad.exr", exrWithHugeAttribute()}}});
    c.push_back({"image-is-folder", "a folder where an image goes", render1, 1, {"node 'plate' at frame 1:", "bad.png: cannot read image: it is a folder"},
                 {{"g.kage", readBad}}, "", 0, [](const fs::path& d) { fs::create_directories(d / "bad.png"); }});
    c.push_back({"image-is-fifo", "a named pipe where an image goes (it would block)", render1, 1, {"node 'plate' at frame 1:", "bad.png: cannot read image: not a regular file"},
                 {{"g.kage", readBad}}, "", 0, [](const fs::path& d) { ::mkfifo((d / "bad.png").c_str(), 0644); }});
    c.push_back({"image-unknown-format", "a file of an unknown format", render1, 1, {"node 'plate' at frame 1:", "bad.xyz: cannot read image: not a PNG, TIFF, OpenEXR or JPEG file"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "bad.xyz"}}, )" + writeFrom("plate"))}, {"bad.xyz", "P6 not really\n"}}});
    c.push_back({"read-file-empty", "a Read with no file", render1, 1, {"node 'plate' at frame 1: parameter 'file' is empty"},
                 {{"g.kage", graph(R"("plate": {"type": "Read"}, )" + writeFrom("plate"))}}});
    c.push_back({"read-colour-space", "a colour space the config does not have", render1, 1, {"node 'plate' at frame 1:", "colour space 'nosuch' is not in the OpenColorIO config"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "frames/walk.####.png", "colorspace": "nosuch"}}, )" + writeFrom("plate"))}}});
    c.push_back({"read-layer-missing", "a layer the file does not have", render1, 1,
                 {"node 'plate' at frame 1:", "layers.exr: no layer 'fog': its layers are character (R, G, B, A), shadow (R, G, B, A)"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "layers.exr", "layer": "fog"}}, )" + writeFrom("plate"))}}, "", 0,
                 [](const fs::path& d) { writeLayersFile(d / "layers.exr", {"character", "shadow"}); }});
    c.push_back({"read-layer-plain", "a layer asked of a file that has none", render1, 1,
                 {"node 'plate' at frame 1:", "walk.0001.png: no layer 'shadow': its layers are \"\" (R, G, B, A)"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "frames/walk.####.png", "layer": "shadow"}}, )" + writeFrom("plate"))}}});
    c.push_back({"mismatched-sizes", "a Composite of a 64 x 48 sequence over a 960 x 540 background", render1, 1,
                 {"node 'comp' at frame 1: input 'A' is 64 x 48 but input 'B' is 960 x 540: both inputs must have the same frame size"},
                 {{"g.kage", graph(plate + R"(, "bg": {"type": "Constant", "params": {"width": 960, "height": 540}}, "comp": {"type": "Composite", "inputs": {"A": "plate", "B": "bg"}}, )" + writeFrom("comp"))}}});
    c.push_back({"mismatched-layers", "EXR layers of different frame sizes", render1, 1, {"node 'write' at frame 1:", "layer 'bg' is 32 x 32 but the first layer is 64 x 48"},
                 {{"g.kage", graph(plate + R"(, "bg": {"type": "Constant", "params": {"width": 32, "height": 32}}, "write": {"type": "Write", "inputs": {"in": "plate", "in2": "bg"}, "params": {"file": "out.####.exr", "layers": "plate,bg"}})")}}});
    // -- Outputs
    c.push_back({"output-dir-under-file", "an output folder that cannot be created (under a regular file)", "render $D/g.kage --frames 1 --output-dir $D/file/out", 2,
                 {"--output-dir ", "file/out: cannot create the folder"}, {{"g.kage", good}, {"file", "a regular file\n"}}});
    c.push_back({"output-subfolder-missing", "a Write into a folder that does not exist", render1, 1, {"node 'write' at frame 1:", "output folder", "nosub' does not exist"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "nosub/out.####.png"))}}});
    c.push_back({"output-read-only", "an output folder on a read-only file system", "render $D/g.kage --frames 1 --output-dir $D/ro", 1,
                 {"node 'write' at frame 1:", "ro/out.0001.png: cannot write image"}, {{"g.kage", good}},
                 "mkdir -p $D/ro && mount -t tmpfs -o ro,size=1m tmpfs $D/ro &&", 0, {}, {}, true, "$D/ro"});
    c.push_back({"output-equals-input", "a Write whose file is the file its Read reads", "render $D/g.kage --frames 1-3", 2,
                 {"node 'write' at frame 1: output file", "copy/walk.0001.png is the file node 'plate' reads at that frame: refusing to overwrite an input"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "$D/copy/walk.####.png"}}, )" + blurWith("1") + ", " + writeFrom("blur", "$D/copy/walk.####.png"))}},
                 "", 0, [](const fs::path& d) { fs::copy(shared() / "frames", d / "copy"); },
                 [](const fs::path& d) {
                     for (const char* f : {"walk.0001.png", "walk.0002.png", "walk.0003.png"})
                         EXPECT_EQ(slurp(d / "copy" / f), slurp(shared() / "frames" / f)) << f << " was overwritten";
                 }});
    c.push_back({"output-equals-input-relative", "the same through --output-dir and a relative Write file", "render $D/g.kage --frames 1-3 --output-dir $D/copy/../copy", 2,
                 {"node 'write' at frame 1: output file", "refusing to overwrite an input"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "copy/walk.####.png"}}, )" + writeFrom("plate", "walk.####.png"))}},
                 "", 0, [](const fs::path& d) { fs::copy(shared() / "frames", d / "copy"); },
                 [](const fs::path& d) { EXPECT_EQ(slurp(d / "copy" / "walk.0002.png"), slurp(shared() / "frames" / "walk.0002.png")); }});
    const std::string bigExr = graph(R"("c": {"type": "Checker", "params": {"width": 256, "height": 256, "size": 1}}, )" +
                                     writeFrom("c", "out.####.exr", R"(, "compression": "none", "data_type": "float")"));
    c.push_back({"disk-full", "a full disk (a 64 KiB tmpfs) under a 1 MiB frame", "render $D/g.kage --frames 1 --output-dir $D/small", 1,
                 {"node 'write' at frame 1:", "small/out.0001.exr: cannot write image", "No space left on device"}, {{"g.kage", bigExr}},
                 "mkdir -p $D/small && mount -t tmpfs -o size=64k tmpfs $D/small &&", 0, {}, {}, true, "$D/small"});
    c.push_back({"file-size-limit-exr", "the file-size limit (ulimit -f 64) under a 1 MiB OpenEXR frame", render1, 1,
                 {"node 'write' at frame 1:", "out/out.0001.exr: cannot write image", "File too large"}, {{"g.kage", bigExr}}, "ulimit -f 64;"});
    c.push_back({"file-size-limit-png", "the file-size limit (ulimit -f 64) under a 256 KiB PNG frame", render1, 1,
                 {"node 'write' at frame 1:", "out/out.0001.png: cannot write image: File too large (the disk is full or the file-size limit is reached)"},
                 {{"g.kage", graph(R"("c": {"type": "Checker", "params": {"width": 256, "height": 256, "size": 1}}, )" + writeFrom("c", "out.####.png", R"(, "png_level": 0)"))}},
                 "ulimit -f 64;"});
    c.push_back({"output-unknown-extension", "an output file of an unknown format", render1, 1, {"node 'write' at frame 1:", "out.0001.xyz: no image format for the extension '.xyz'"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "out.####.xyz"))}}});
    c.push_back({"output-colour-space", "an output colour space the config does not have", render1, 1, {"node 'write' at frame 1:", "colour space 'nosuch' is not in the OpenColorIO config"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "out.####.png", R"(, "colorspace": "nosuch")"))}}});
    c.push_back({"output-layers-png", "several layers into a PNG", render1, 1, {"node 'write' at frame 1:", "several layers need a multi-part format (OpenEXR, .exr)"},
                 {{"g.kage", graph(plate + R"(, "write": {"type": "Write", "inputs": {"in": "plate", "in2": "plate"}, "params": {"file": "out.####.png", "layers": "a,b"}})")}}});
    c.push_back({"output-layers-unnamed", "two connected layers without names", render1, 1, {"node 'write' at frame 1: parameter 'layers' must name the 2 connected inputs"},
                 {{"g.kage", graph(plate + R"(, "write": {"type": "Write", "inputs": {"in": "plate", "in2": "plate"}, "params": {"file": "out.####.exr"}})")}}});
    c.push_back({"output-folder-in-the-way", "a folder where the output file goes", render1, 1, {"node 'write' at frame 1:", "out.0001.png: cannot write image: a folder of that name is in the way"},
                 {{"g.kage", good}}, "", 0, [](const fs::path& d) { fs::create_directories(d / "out" / "out.0001.png"); }});
    c.push_back({"write-file-empty", "a Write with no file", render1, 1, {"node 'write' at frame 1: parameter 'file' is empty"},
                 {{"g.kage", graph(plate + R"(, "write": {"type": "Write", "inputs": {"in": "plate"}})")}}});
    // -- The command line
    c.push_back({"frames-zero-step", "--frames 10-1x0", "render $D/g.kage --frames 10-1x0", 2, {"frame list '10-1x0': '10-1x0' needs a positive whole step after 'x'"}, {{"g.kage", good}}});
    c.push_back({"frames-junk", "--frames abc", "render $D/g.kage --frames abc", 2, {"frame list 'abc': 'abc' is not a frame number"}, {{"g.kage", good}}});
    c.push_back({"frames-empty-part", "--frames 1,,3", "render $D/g.kage --frames 1,,3", 2, {"frame list '1,,3': '' is empty"}, {{"g.kage", good}}});
    c.push_back({"frames-too-many", "--frames 1-2000000000", "render $D/g.kage --frames 1-2000000000", 2, {"'1-2000000000' has more than a million frames"}, {{"g.kage", good}}});
    c.push_back({"frames-overflow", "--frames 1-99999999999", "render $D/g.kage --frames 1-99999999999", 2, {"'1-99999999999' is not a range"}, {{"g.kage", good}}});
    c.push_back({"set-no-node", "--set nosuch.param=1", "render $D/g.kage --set nosuch.param=1", 2, {"--set nosuch.param: no node 'nosuch'"}, {{"g.kage", good}}});
    c.push_back({"set-no-param", "--set blur.sigmaa=1", "render $D/g.kage --set blur.sigmaa=1", 2, {"--set blur.sigmaa: node 'blur' has no parameter 'sigmaa'", "did you mean 'sigma'"},
                 {{"g.kage", good}}});
    c.push_back({"set-no-value", "--set blur.sigma (no value)", "render $D/g.kage --set blur.sigma", 2, {"--set 'blur.sigma': expected NODE.PARAM=VALUE"}, {{"g.kage", good}}});
    c.push_back({"set-out-of-range", "--set blur.sigma=-1", "render $D/g.kage --set blur.sigma=-1", 2, {"--set blur.sigma: -1 is out of range [0, 1000]"}, {{"g.kage", good}}});
    c.push_back({"set-nan", "--set blur.sigma=nan", "render $D/g.kage --set blur.sigma=nan", 2, {"--set blur.sigma: expects a float, got \"nan\""}, {{"g.kage", good}}});
    c.push_back({"set-inf", "--set blur.sigma=inf", "render $D/g.kage --set blur.sigma=inf", 2, {"--set blur.sigma: expects a float, got \"inf\""}, {{"g.kage", good}}});
    c.push_back({"set-bad-keys", "--set with keys out of order", "render $D/g.kage --set 'blur.sigma={\"keys\": [[3, 1], [2, 1]]}'", 2,
                 {"--set blur.sigma: keys must be in increasing frame order"}, {{"g.kage", good}}});
    c.push_back({"set-map-resolution", "--set shadow.map_resolution=1e9", "render $D/g.kage --set shadow.map_resolution=1e9", 2,
                 {"--set shadow.map_resolution: 1e+09 is out of range [16, 16384]"},
                 {{"g.kage", graph(plate + ", " + shadowWith("") + ", " + writeFrom("shadow"))}}});
    c.push_back({"set-overhead-lights-odd", "--set shadow.overhead_lights=5", "render $D/g.kage --set shadow.overhead_lights=5", 2,
                 {"--set shadow.overhead_lights:", "even"}, {{"g.kage", graph(plate + ", " + shadowWith("") + ", " + writeFrom("shadow"))}}});
    c.push_back({"threads-negative", "--threads -3", "render $D/g.kage --threads -3", 2, {"--threads"}, {{"g.kage", good}}});
    c.push_back({"threads-junk", "--threads many", "render $D/g.kage --threads many", 2, {"--threads"}, {{"g.kage", good}}});
    c.push_back({"cache-zero", "--cache-mb 0", "render $D/g.kage --cache-mb 0", 2, {"--cache-mb"}, {{"g.kage", good}}});
    c.push_back({"unknown-option", "an unknown option", "render $D/g.kage --frobnicate", 2, {"--frobnicate"}, {{"g.kage", good}}});
    c.push_back({"unknown-command", "an unknown command", "frobnicate", 2, {"kage: unknown command 'frobnicate'"}, {}});
    c.push_back({"no-graph-argument", "render without a graph", "render", 2, {"graph"}, {}});
    // -- Issue 15: output that cannot be corrupted or hijacked, and nothing substituted silently
    c.push_back({"two-writes-one-file", "two Write nodes onto one file", render1, 2,
                 {"node 'write2' at frame 1: output file", "out/out.0001.png is also written by node 'write' at frame 1: two Write nodes onto one file"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate") + R"(, "write2": {"type": "Write", "inputs": {"in": "plate"}, "params": {"file": "out.%04d.png"}})")}}});
    c.push_back({"write-no-frame-token", "a Write without a frame token over three frames", "render $D/g.kage --frames 1-3 --output-dir $D/out", 2,
                 {"node 'write' at frame 2: output file", "out/still.png is the file it writes at frame 1: its file has no frame token"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "still.png"))}}});
    c.push_back({"output-png-half", "a PNG asked for half pixels", render1, 1, {"node 'write' at frame 1:", "PNG (.png) holds uint8 or uint16 pixels, not half (parameter 'data_type')"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "out.####.png", R"(, "data_type": "half")"))}}});
    c.push_back({"output-exr-uint8", "an OpenEXR asked for uint8 pixels", render1, 1, {"node 'write' at frame 1:", "OpenEXR (.exr) holds half or float pixels, not uint8"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "out.####.exr", R"(, "data_type": "uint8")"))}}});
    c.push_back({"output-tiff-half", "a TIFF asked for half pixels", render1, 1, {"node 'write' at frame 1:", "TIFF (.tif) holds uint16, uint8 or float pixels, not half"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "out.####.tif", R"(, "data_type": "half")"))}}});
    c.push_back({"output-exr-compression", "an OpenEXR compression that does not exist", render1, 1,
                 {"node 'write' at frame 1:", "OpenEXR (.exr) compression 'zipp' is not one of zip, none, rle, zips, piz, pxr24, b44, b44a, dwaa or dwab"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "out.####.exr", R"(, "compression": "zipp")"))}}});
    c.push_back({"output-png-compression", "a compression asked of a PNG", render1, 1, {"node 'write' at frame 1:", "PNG (.png) has no compression to choose, not 'zip'", "png_level"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "out.####.png", R"(, "compression": "zip")"))}}});
    c.push_back({"output-format-unsupported", "an output format kage does not write (BMP)", render1, 1,
                 {"node 'write' at frame 1:", "out.0001.bmp: no image format for the extension '.bmp': kage writes PNG (.png)"},
                 {{"g.kage", graph(plate + ", " + writeFrom("plate", "out.####.bmp"))}}});
    // Each format kage writes, on a full disk (a 64 KiB tmpfs) and past the file-size limit.
    const std::string bigChecker = R"("c": {"type": "Checker", "params": {"width": 256, "height": 256, "size": 1}}, )";
    const std::vector<std::tuple<std::string, std::string, std::string>> formats{
        {"png", graph(bigChecker + writeFrom("c", "out.####.png", R"(, "png_level": 0)")), "a 256 KiB PNG frame"},
        {"jpeg", graph(R"("c": {"type": "Checker", "params": {"width": 512, "height": 512, "size": 1}}, )" + writeFrom("c", "out.####.jpg")), "a 180 KiB JPEG frame"},
        {"tiff", graph(bigChecker + writeFrom("c", "out.####.tif", R"(, "compression": "none")")), "a 512 KiB TIFF frame"},
        {"sgi", graph(bigChecker + writeFrom("c", "out.####.sgi")), "a 256 KiB SGI frame"},
        {"exr-layers", graph(bigChecker + R"("write": {"type": "Write", "inputs": {"in": "c", "in2": "c"}, "params": {"file": "out.####.exr", "layers": "a,b", "compression": "none", "data_type": "float"}})"),
         "a 2 MiB two-part OpenEXR frame"},
    };
    for (const auto& [name, g, what] : formats) {
        const std::string file = name == "exr-layers" ? "out.0001.exr" : name == "jpeg" ? "out.0001.jpg" : name == "tiff" ? "out.0001.tif" : "out.0001." + name;
        if (name != "png")
            c.push_back({"file-size-limit-" + name, "the file-size limit (ulimit -f 64) under " + what, render1, 1,
                         {"node 'write' at frame 1:", "out/" + file + ": cannot write image"}, {{"g.kage", g}}, "ulimit -f 64;"});
        c.push_back({"disk-full-" + name, "a full disk (a 64 KiB tmpfs) under " + what, "render $D/g.kage --frames 1 --output-dir $D/small", 1,
                     {"node 'write' at frame 1:", "small/" + file + ": cannot write image"}, {{"g.kage", g}},
                     "mkdir -p $D/small && mount -t tmpfs -o size=64k tmpfs $D/small &&", 0, {}, {}, true, "$D/small"});
    }
    c.push_back({"nul-in-path", "a NUL inside a Read's file (\"a\\u0000b.png\")", render1, 2, {"g.kage:1:", "node 'plate': parameter 'file' holds a NUL character (\\u0000), which no path or name may hold"},
                 {{"g.kage", graph(R"("plate": {"type": "Read", "params": {"file": "a\u0000b.png"}}, )" + writeFrom("plate"))}, {"a", "not an image\n"}}});
    c.push_back({"nul-in-set", "a NUL inside a --set path", "render $D/g.kage --set 'plate.file=\"frames/walk.####.png\\u0000x\"'", 2,
                 {"--set plate.file: holds a NUL character (\\u0000)"}, {{"g.kage", good}}});
    c.push_back({"nul-in-group-file", "a NUL inside a group's file", render1, 2, {"g.kage:1:", "group node 'g': its \"file\" holds a NUL character"},
                 {{"g.kage", graph(R"("g": {"type": "Group", "file": "a.kage\u0000x"}, )" + writeFrom("g"))}}});
    c.push_back({"version-huge", "a format version past 32 bits (4294967297, which is 1 truncated to 32 bits)", render1, 2,
                 {"g.kage:1:2", "format version 4294967297 is newer than this kage reads (1)"}, {{"g.kage", R"({"kage": 4294967297, "nodes": {}})"}}});
    c.push_back({"cache-nan", "--cache-mb nan", "render $D/g.kage --cache-mb nan", 2, {"--cache-mb nan: the cache budget is a number of MiB from 1 to 1048576"}, {{"g.kage", good}}});
    c.push_back({"cache-huge", "--cache-mb 1e300", "render $D/g.kage --cache-mb 1e300", 2, {"--cache-mb 1e300: the cache budget is a number of MiB from 1 to 1048576"}, {{"g.kage", good}}});
    c.push_back({"threads-huge", "--threads 100000", "render $D/g.kage --threads 100000", 2, {"--threads 100000: at most 1024 (0 for every core)"}, {{"g.kage", good}}});
    c.push_back({"frames-empty", "--frames \"\"", "render $D/g.kage --frames ''", 2, {"--frames '': the frame list is empty"}, {{"g.kage", good}}});
    c.push_back({"ocio-config-fifo", "a named pipe as the graph's ocio_config (it would block)", render1, 2,
                 {"pipe.ocio: ocio_config: cannot load OpenColorIO config: not a regular file"},
                 {{"g.kage", R"({"kage": 1, "settings": {"ocio_config": "pipe.ocio"}, "nodes": {)" + plate + ", " + writeFrom("plate") + "}}\n"}}, "", 0,
                 [](const fs::path& d) { ::mkfifo((d / "pipe.ocio").c_str(), 0644); }});
    c.push_back({"ocio-env-fifo", "a named pipe as $OCIO (it would block)", render1, 2, {"pipe.ocio: $OCIO: cannot load OpenColorIO config: not a regular file"},
                 {{"g.kage", good}}, "export OCIO=$D/pipe.ocio;", 0, [](const fs::path& d) { ::mkfifo((d / "pipe.ocio").c_str(), 0644); }});
    // -- Plugins (KAGE_PLUGIN_PATH, a graph's settings.plugins): one error naming the file, and
    // nothing of a bad plugin registered
    c.push_back({"plugin-not-a-library", "a plugin on KAGE_PLUGIN_PATH that is not a shared library", "nodes", 2,
                 {"notes.so: not a plugin: not a shared library"}, {{"notes.so", "a text file named like a library\n"}},
                 "export KAGE_PLUGIN_PATH=$D/notes.so;"});
    c.push_back({"plugin-no-register", "a shared library without kage's registration function", "nodes", 2,
                 {"no_register.so: not a kage plugin: it exports no kage_plugin_register function"}, {},
                 "export KAGE_PLUGIN_PATH=$PLUGINS/no_register.so;"});
    c.push_back({"plugin-api-version", "a plugin built against another plugin API version", "nodes", 2,
                 {"future_api.so: built against kage plugin API version 2, but this kage speaks version 1"}, {},
                 "export KAGE_PLUGIN_PATH=$PLUGINS/future_api.so;"});
    c.push_back({"plugin-register-throws", "a plugin whose registration throws", "nodes", 2,
                 {"throws.so: the plugin's registration failed: the licence server is unreachable"}, {},
                 "export KAGE_PLUGIN_PATH=$PLUGINS/throws.so;"});
    c.push_back({"plugin-duplicate-builtin", "a plugin type named as a built-in (Blur)", "nodes", 2,
                 {"duplicate_builtin.so: node type 'Blur' is already a built-in type: none of the plugin's types is registered"}, {},
                 "export KAGE_PLUGIN_PATH=$PLUGINS/duplicate_builtin.so;"});
    c.push_back({"plugin-duplicate-plugin", "two plugins with a type of the same name (Exposure)", "nodes", 2,
                 {"exposure_again.so: node type 'Exposure' is already a type of the plugin ", "libexposure.so"}, {},
                 "export KAGE_PLUGIN_PATH=$EXPOSURE:$PLUGINS/exposure_again.so;"});
    c.push_back({"plugin-path-missing", "a KAGE_PLUGIN_PATH entry that does not exist", "nodes", 2,
                 {"KAGE_PLUGIN_PATH: $D/nosuch: no such file or folder"}, {}, "export KAGE_PLUGIN_PATH=$D/nosuch;"});
    c.push_back({"plugin-missing-type", "a graph using a node type that no loaded plugin provides", render1, 2,
                 {"g.kage:1:", "node 'bright': unknown node type 'Exposure'", "KAGE_PLUGIN_PATH"},
                 {{"g.kage", graph(plate + R"(, "bright": {"type": "Exposure", "inputs": {"in": "plate"}}, )" + writeFrom("bright"))}},
                 "unset KAGE_PLUGIN_PATH;"});
    c.push_back({"plugin-settings-missing", "a graph's settings.plugins naming a file that does not exist", render1, 2,
                 {"g.kage:1:", "setting 'plugins': $D/nosuch.so: cannot load plugin: no such file"},
                 {{"g.kage", R"({"kage": 1, "settings": {"plugins": ["nosuch.so"]}, "nodes": {}})"}}});
    c.push_back({"plugin-settings-not-a-list", "a graph's settings.plugins that is not a list", render1, 2,
                 {"g.kage:1:", "setting 'plugins' is a list of plugin files"},
                 {{"g.kage", R"({"kage": 1, "settings": {"plugins": "libexposure.so"}, "nodes": {}})"}}});
    // -- Issue 14: incremental renders and the farm (the cases a cluster is needed for are in
    // tests/farm/farm_test.cpp, against a real one)
    const auto newerManifest = [](const fs::path& d) {
        fs::create_directories(d / "shot");
        std::ofstream(d / "shot" / ".kage-manifest.json") << R"({"kage_manifest": 99, "files": {}})";
    };
    c.push_back({"manifest-newer", "a render manifest from a newer kage", "render $D/g.kage --frames 1 --incremental --output-dir $D/shot", 2,
                 {"$D/shot/.kage-manifest.json: a render manifest of version 99, from a newer kage"}, {{"g.kage", good}}, "", 0, newerManifest});
    c.push_back({"farm-chunk-zero", "kage farm submit --chunk 0", "farm submit $D/g.kage --chunk 0 --output-dir $D/out", 2,
                 {"--chunk 0: a task renders at least one frame"}, {{"g.kage", good}}});
    c.push_back({"farm-no-sbatch", "kage farm submit with no sbatch on PATH", "farm submit $D/g.kage --output-dir $D/out", 2,
                 {"sbatch: not found on PATH"}, {{"g.kage", good}}, "export PATH=/nonexistent;"});
    c.push_back({"farm-not-a-job", "kage farm status of a folder that is not a job", "farm status $D", 2,
                 {"$D/job.json: cannot read the farm job", "no such file"}, {}});
    const auto newerJob = [](const fs::path& d) {
        fs::create_directories(d / "job");
        std::ofstream(d / "job" / "job.json") << R"({"kage_farm": 99, "job": "shot-20270101-000000"})";
    };
    c.push_back({"farm-job-newer", "kage farm resume of a job folder from a newer kage", "farm resume $D/job", 2,
                 {"$D/job/job.json: a farm job of version 99, from a newer kage"}, {}, "", 0, newerJob});
    return c;
}

// What kage printed, with this run's folders replaced by names that do not change.
std::string normalise(std::string s, const fs::path& d)
{
    const auto replaceAll = [&](const std::string& from, const std::string& to) {
        for (size_t k; !from.empty() && (k = s.find(from)) != std::string::npos;) s.replace(k, from.size(), to);
    };
    replaceAll(d.string(), "$D");
    replaceAll(shared().string(), "$S");
    // Before $SRC: the build folder (whose name differs between builds) may lie in the source's.
    replaceAll(fs::weakly_canonical(KAGE_EXPOSURE_PLUGIN).string(), "$EXPOSURE");
    replaceAll(fs::path(KAGE_EXPOSURE_PLUGIN).string(), "$EXPOSURE");
    replaceAll(fs::weakly_canonical(KAGE_TEST_PLUGINS).string(), "$PLUGINS");
    replaceAll(fs::path(KAGE_TEST_PLUGINS).string(), "$PLUGINS");
    replaceAll(fs::weakly_canonical(KAGE_SOURCE_DIR).string(), "$SRC");
    replaceAll(fs::path(KAGE_SOURCE_DIR).string(), "$SRC");
    s = std::regex_replace(s, std::regex("kage-tmp-[0-9a-f]{8}-[0-9]+-[a-z0-9]{12}"), "kage-tmp-HOST-PID-RANDOM");
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
}

std::string docEntry(size_t number, const Case& c, const std::string& command, const std::string& message)
{
    std::ostringstream os;
    os << "### " << number << ". `" << c.id << "`: " << c.what << "\n\n"
       << "`" << command << "` exits " << c.code << ":\n\n```text\n" << message << "\n```\n";
    return os.str();
}

std::string substitute(std::string s, const fs::path& d)
{
    const auto replaceAll = [&](const std::string& from, const std::string& to) {
        for (size_t k = 0; (k = s.find(from, k)) != std::string::npos; k += to.size()) s.replace(k, from.size(), to);
    };
    replaceAll("$D", d.string());
    replaceAll("$SRC", KAGE_SOURCE_DIR);
    replaceAll("$PLUGINS", KAGE_TEST_PLUGINS);
    replaceAll("$EXPOSURE", KAGE_EXPOSURE_PLUGIN);
    replaceAll("$S", shared().string());
    return s;
}

std::map<std::string, std::string>& collected()
{
    static std::map<std::string, std::string> m;
    return m;
}

const std::string docHeader = R"(# kage: the catalogue of bad inputs

Every entry is a test in `tests/apps/errors_test.cpp`: kage is run on one bad graph, image, output
or argument and must exit with the code shown (2 a graph or usage error, found before any frame is
rendered; 1 a frame that failed), print the message shown on stderr, never crash, and leave no
partial or temporary file behind. `$D` stands for the test's folder, `$S` for a folder of shared
inputs (three 64 x 48 frames `frames/walk.####.png`), `$SRC` for kage's source folder, `$PLUGINS`
for the folder of the test's bad plugins (`tests/plugins/`) and `$EXPOSURE` for the example plugin
(`examples/custom_node/`).

Generated by `KAGE_UPDATE_ERRORS_DOC=1 build/release/tests/apps_errors_test`; a test checks it is
current.
)";

fs::path docPath() { return fs::path(KAGE_SOURCE_DIR) / "docs" / "errors.md"; }

class Errors : public ::testing::TestWithParam<size_t> {
public:
    static void TearDownTestSuite()
    {
        if (!std::getenv("KAGE_UPDATE_ERRORS_DOC")) return;
        const std::vector<Case> all = catalogue();
        std::ostringstream os;
        os << docHeader;
        size_t n = 0;
        for (const Case& c : all) {
            ++n;
            auto it = collected().find(c.id);
            if (it != collected().end()) os << "\n" << it->second;
        }
        std::ofstream(docPath()) << os.str();
        std::cout << "wrote " << docPath() << " (" << collected().size() << " of " << all.size() << " cases)\n";
    }
};

} // namespace

// Prepares a case's folder and runs kage on it.
Outcome runCase(const Case& c, const fs::path& d)
{
    fs::create_directory_symlink(shared() / "frames", d / "frames");
    for (const auto& [name, content] : c.files) {
        std::ofstream f(d / substitute(name, d), std::ios::binary);
        f << substitute(content, d);
    }
    if (c.setup) c.setup(d);
    const std::string args = substitute(c.args, d);
    // In a private mount namespace the tmpfs goes when kage does, so the shell there lists what
    // kage left on it.
    if (c.unshare)
        return runKage(args, d, "", "exec unshare -m sh -c '" + substitute(c.prefix, d) + " \"$0\" \"$@\"; rc=$?; ls -A " + substitute(c.listing, d) +
                                        " > " + (d / "listing").string() + "; exit $rc'");
    return runKage(args, d, substitute(c.prefix, d));
}

fs::path caseDir(const Case& c) { return shared().parent_path() / ("kage_errors_" + c.id + "_" + std::to_string(::getpid())); }

// Every case's outcome. kage takes most of a second just to start (it links some 260 shared
// libraries through OpenImageIO), so the cases run a few at a time, once, the first time one
// is asked for; each test then checks its own.
// A case run under `ulimit -v`, which an AddressSanitizer build cannot start under.
bool needsAddressSpaceLimit(const Case& c)
{
#ifdef KAGE_SANITIZE
    return c.prefix.find("ulimit -v") != std::string::npos;
#else
    (void)c;
    return false;
#endif
}

const Outcome& outcome(const std::string& id)
{
    static std::map<std::string, Outcome> outcomes;
    static std::once_flag once;
    std::call_once(once, [] {
        const std::vector<Case> all = catalogue();
        shared();
        canUnshare();
        std::mutex m;
        size_t next = 0;
        std::vector<std::thread> workers;
        for (int w = 0; w < 3; ++w)
            workers.emplace_back([&] {
                for (;;) {
                    size_t i;
                    {
                        std::lock_guard lock(m);
                        if (next == all.size()) return;
                        i = next++;
                    }
                    const Case& c = all[i];
                    if (c.unshare && !canUnshare()) continue;
                    if (needsAddressSpaceLimit(c)) continue;
                    const fs::path d = caseDir(c);
                    fs::remove_all(d);
                    fs::create_directories(d);
                    Outcome r = runCase(c, d);
                    std::lock_guard lock(m);
                    outcomes[c.id] = std::move(r);
                }
            });
        for (std::thread& t : workers) t.join();
    });
    return outcomes.at(id);
}

TEST_P(Errors, GivesOneClearErrorAndTheDocumentedExitCodeAndLeavesNoPartialFile)
{
    const std::vector<Case> all = catalogue();
    const Case& c = all[GetParam()];
    if (c.unshare && !canUnshare()) GTEST_SKIP() << "needs unshare -m to mount a tmpfs";
    if (needsAddressSpaceLimit(c))
        GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space and cannot start under ulimit -v: the optimised build runs this case";
    const fs::path d = caseDir(c);
    const Outcome& r = outcome(c.id);
    const std::string message = normalise(r.err, d);

    EXPECT_EQ(r.signal, 0) << "kage died of signal " << r.signal << "\n" << r.err;
    EXPECT_NE(r.code, 0);
    EXPECT_EQ(r.code, c.code) << r.err;
    EXPECT_FALSE(message.empty());
    for (const std::string& m : c.mentions) EXPECT_TRUE(contains(r.err, substitute(m, d))) << "expected '" << m << "' in:\n" << r.err;
    for (const char* bad : {"unexpected error", "terminate called", "Sanitizer", "runtime error", "Segmentation", "Aborted"})
        EXPECT_FALSE(contains(r.err, bad)) << r.err;
    // No partial or temporary file: whatever is in the output folder is a complete image.
    int outputs = 0;
    for (const fs::path& out : {d / "out", d / "small", d / "ro"}) {
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(out, ec)) {
            EXPECT_FALSE(contains(e.path().filename().string(), "kage-tmp")) << e.path();
            if (!e.is_regular_file()) continue;
            ++outputs;
            auto in = OIIO::ImageInput::open(e.path().string());
            ASSERT_TRUE(in) << "unreadable output " << e.path();
            std::vector<float> px(size_t(in->spec().image_pixels()) * size_t(in->spec().nchannels));
            EXPECT_TRUE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, px.data())) << "truncated output " << e.path();
        }
    }
    EXPECT_EQ(outputs, c.outputs);
    if (c.unshare) {
        EXPECT_TRUE(fs::exists(d / "listing"));
        EXPECT_EQ(slurp(d / "listing"), "") << "left on the tmpfs";
    }
    if (c.check) c.check(d);

    // Its entry in docs/errors.md is current.
    std::string command = "kage " + c.args;
    if (!c.prefix.empty()) command = c.prefix + " " + command;
    if (c.unshare) command = "unshare -m sh -c '" + command + "'";
    const std::string entry = docEntry(GetParam() + 1, c, command, message);
    collected()[c.id] = entry;
    if (!std::getenv("KAGE_UPDATE_ERRORS_DOC")) {
        EXPECT_TRUE(contains(slurp(docPath()), entry)) << "docs/errors.md is out of date; regenerate it with KAGE_UPDATE_ERRORS_DOC=1 apps_errors_test. "
                                                        << "This case's entry is:\n" << entry;
    }
    if (!HasFailure()) fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Catalogue, Errors, ::testing::Range(size_t(0), catalogue().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) {
                             std::string name = catalogue()[info.param].id;
                             for (char& ch : name)
                                 if (!std::isalnum((unsigned char)ch)) ch = '_';
                             return name;
                         });

TEST(ErrorsDoc, ListsEveryCaseOfTheCatalogueAndNothingElse)
{
    const std::vector<Case> all = catalogue();
    EXPECT_GE(all.size(), 40u);
    std::set<std::string> ids;
    for (const Case& c : all) EXPECT_TRUE(ids.insert(c.id).second) << "duplicate id " << c.id;
    const std::string doc = slurp(docPath());
    EXPECT_TRUE(contains(doc, docHeader)) << "docs/errors.md has an out-of-date header";
    std::set<std::string> documented;
    const std::regex entry("### [0-9]+\\. `([a-z0-9-]+)`");
    for (auto it = std::sregex_iterator(doc.begin(), doc.end(), entry); it != std::sregex_iterator(); ++it) documented.insert((*it)[1].str());
    EXPECT_EQ(documented, ids);
}

// The missing-frame policies that are not errors: hold repeats the nearest earlier frame, black
// gives a transparent frame of the sequence's size.
TEST(MissingFrames, HoldAndBlackRenderPastAGap)
{
    const fs::path d = scratch("kage_errors_policies");
    const auto graphWith = [&](const std::string& policy) {
        return substitute(graph(R"("plate": {"type": "Read", "params": {"file": "$S/frames/walk.####.png", "missing": ")" + policy + R"("}}, )" +
                                writeFrom("plate", "out.####.exr", R"(, "data_type": "float")")),
                          d);
    };
    std::ofstream(d / "hold.kage") << graphWith("hold");
    std::ofstream(d / "black.kage") << graphWith("black");
    Outcome r = runKage("render " + (d / "hold.kage").string() + " --frames 3,5 --output-dir " + (d / "hold").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    r = runKage("render " + (d / "black.kage").string() + " --frames 5 --output-dir " + (d / "black").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto pixels = [](const fs::path& p) {
        auto in = OIIO::ImageInput::open(p.string());
        std::vector<float> px;
        if (!in) return px;
        px.resize(size_t(in->spec().image_pixels()) * 4);
        if (!in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data())) px.clear();
        return px;
    };
    const std::vector<float> held = pixels(d / "hold" / "out.0005.exr"), three = pixels(d / "hold" / "out.0003.exr");
    ASSERT_EQ(three.size(), size_t(64 * 48 * 4));
    EXPECT_EQ(held, three);
    const std::vector<float> black = pixels(d / "black" / "out.0005.exr");
    ASSERT_EQ(black.size(), size_t(64 * 48 * 4));
    EXPECT_EQ(*std::max_element(black.begin(), black.end()), 0.0f);
    fs::remove_all(d);
}
