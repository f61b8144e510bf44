// ShadowMapProject held to shared/shadow-model.md.
//
// The reference below is a ray caster written from the model's text alone (it uses no node code
// and not nodes/shadow_geometry.h): for each output pixel, the camera ray meets the (declined,
// shifted) ground at the receiver point G; the segment from G toward the light, where it crosses the
// layer plane strictly between, samples the occluder's alpha bilinearly (texels outside the W x H
// grid are 0). The node, which computes the same thing with a shadow map, must agree with it at
// the model's thresholds: masks (s >= 0.5) with an IoU of at least 0.98, and a mean absolute
// difference over the union of the masks of at most 0.02.
#include "core/error.h"
#include "core/image.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <regex>
#include <string>
#include <vector>

using namespace kage;
using kage::testing::NodeHarness;

namespace {

// ---- A little vector algebra, for the reference only -------------------------------------------

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double radians(double deg) { return deg * 3.14159265358979323846 / 180.0; }

// ---- Synthetic occluders -----------------------------------------------------------------------

// An axis-aligned ellipse in image coordinates (u right, v down).
struct Ellipse {
    double cu, cv, ru, rv;
    bool inside(double u, double v) const
    {
        const double a = (u - cu) / ru, b = (v - cv) / rv;
        return a * a + b * b <= 1;
    }
};

// Premultiplied RGBA: a skin-ish colour times the coverage of the union of `parts`, anti-aliased by
// 4 x 4 supersampling. The data window is the parts' bounding box (one pixel more), clipped to the
// frame, unless `window` is given.
Image drawShapes(int W, int H, const std::vector<Ellipse>& parts, std::optional<Box2i> window = std::nullopt)
{
    Box2i bounds{};
    for (const Ellipse& e : parts) {
        const Box2i b{int(std::floor(e.cu - e.ru)) - 1, int(std::floor(e.cv - e.rv)) - 1, int(std::ceil(e.cu + e.ru)) + 1,
                      int(std::ceil(e.cv + e.rv)) + 1};
        bounds = unite(bounds, b);
    }
    const Box2i frame{0, 0, W, H};
    Image img(frame, window ? *window : intersect(bounds, frame));
    const Box2i w = intersect(img.dataWindow(), frame);
    constexpr int ss = 4;
    for (int j = w.y0; j < w.y1; ++j)
        for (int i = w.x0; i < w.x1; ++i) {
            int hits = 0;
            for (int b = 0; b < ss; ++b)
                for (int a = 0; a < ss; ++a) {
                    const double u = i + (a + 0.5) / ss, v = j + (b + 0.5) / ss;
                    hits += std::any_of(parts.begin(), parts.end(), [&](const Ellipse& e) { return e.inside(u, v); });
                }
            const float alpha = float(hits) / float(ss * ss);
            float* p = img.pixel(i, j);
            p[0] = 0.8f * alpha;
            p[1] = 0.6f * alpha;
            p[2] = 0.5f * alpha;
            p[3] = alpha;
        }
    return img;
}

// A standing figure `height` pixels tall whose feet touch image row `feet` at column `cu`: an
// elliptic body, a round head and an arm held out to the right (so the shape is not symmetric).
std::vector<Ellipse> figureParts(double cu, double feet, double height)
{
    const double h = height;
    return {
        {cu, feet - 0.36 * h, 0.17 * h, 0.36 * h},               // body
        {cu, feet - h + 0.14 * h, 0.14 * h, 0.14 * h},           // head
        {cu + 0.24 * h, feet - 0.52 * h, 0.16 * h, 0.05 * h},    // arm
    };
}

Image figure(int W, int H, double cu, double feet, double height) { return drawShapes(W, H, figureParts(cu, feet, height)); }

// The main test layer: 240 x 160, a 90 pixel figure standing at column 110 on row 140.
constexpr int kW = 240, kH = 160;
Image mainFigure() { return figure(kW, kH, 110, 140, 90); }

// ---- The parameters of a case, for the node and for the reference alike --------------------------

struct Scene {
    std::string name;
    std::optional<double> cameraDistance, horizonRow, groundRow, lightDistance;  // nothing: auto
    double declination = 90;
    double shiftX = 0, shiftD = 0;
    bool directional = false;
    double azimuth = 30, elevation = 45;
    std::optional<V3> lightPosition;
    int mapResolution = 2048;
    int pcf = 1;
};

// Sets on the node only what differs from the model's defaults, so the node's defaults are held to
// the model's too.
void apply(NodeHarness& h, const Scene& s)
{
    if (s.cameraDistance) h.set("camera_distance", *s.cameraDistance);
    if (s.horizonRow) h.set("horizon_row", *s.horizonRow);
    if (s.groundRow) h.set("ground_row", *s.groundRow);
    if (s.lightDistance) h.set("light_distance", *s.lightDistance);
    if (s.declination != 90) h.set("declination", s.declination);
    if (s.shiftX != 0 || s.shiftD != 0) h.set("shift", "[" + std::to_string(s.shiftX) + ", " + std::to_string(s.shiftD) + "]");
    if (s.directional) h.set("light_type", "directional");
    if (s.azimuth != 30) h.set("light_azimuth", s.azimuth);
    if (s.elevation != 45) h.set("light_elevation", s.elevation);
    if (s.lightPosition)
        h.set("light_position", "[" + std::to_string(s.lightPosition->x) + ", " + std::to_string(s.lightPosition->y) + ", " +
                                    std::to_string(s.lightPosition->z) + "]");
    h.set("map_resolution", s.mapResolution);
    h.set("pcf_radius", s.pcf);
}

// ---- The reference -------------------------------------------------------------------------------

// What the reference frame's raw alpha fixes: the lowest row j_max holding a pixel of alpha >= 0.5,
// and the median of those pixels' centre u.
struct RefStats {
    long count = 0;
    int jMax = -1;
    double medianU = 0;
};

RefStats referenceStats(const Image& img)
{
    std::vector<double> us;
    RefStats st;
    for (int j = 0; j < img.frameHeight(); ++j)
        for (int i = 0; i < img.frameWidth(); ++i)
            if (img.at(i, j, 3) >= 0.5f) {
                us.push_back(i + 0.5);
                st.jMax = j;
            }
    st.count = long(us.size());
    if (us.empty()) return st;
    std::sort(us.begin(), us.end());
    const size_t n = us.size();
    st.medianU = n % 2 ? us[n / 2] : 0.5 * (us[n / 2 - 1] + us[n / 2]);
    return st;
}

// The hard shadow S at every pixel of the frame grown by `overscan`, in all four channels.
Image referenceShadow(const Image& occluder, const RefStats& st, const Scene& s, int overscan)
{
    const int W = occluder.frameWidth(), H = occluder.frameHeight();
    const Box2i frame{0, 0, W, H};
    const Box2i region{-overscan, -overscan, W + overscan, H + overscan};
    Image out(frame, region);

    // Camera.
    const double D = s.cameraDistance.value_or(3.0 * H);
    const double cy = H / 2.0 - s.horizonRow.value_or(H / 2.0);
    const V3 C{0, cy, D};
    // Ground.
    const double groundRow = s.groundRow ? *s.groundRow : double(st.jMax + 1);
    const double yg = H / 2.0 - groundRow;
    const double th = radians(s.declination);
    const V3 d{0, std::cos(th), -std::sin(th)};
    const V3 n{0, std::sin(th), std::cos(th)};
    const V3 O{0, yg, 0};
    const V3 ex{1, 0, 0};
    // Light.
    const double phi = radians(s.azimuth), eps = radians(s.elevation);
    const V3 omega{std::cos(eps) * std::sin(phi), std::sin(eps), std::cos(eps) * std::cos(phi)};
    const V3 P0{st.medianU - W / 2.0, yg, 0};
    const double r = s.lightDistance.value_or(2.0 * H);
    const V3 L = s.lightPosition ? *s.lightPosition : P0 + r * omega;

    // The upper-side rules: the camera must see the side n points to, and the light be on it.
    const bool cameraAbove = dot(n, C - O) > 0;
    const bool lightAbove = s.directional ? dot(n, omega) > 0 : dot(n, L - O) > 0;
    if (!cameraAbove || !lightAbove) return out;

    const auto texel = [&](int i, int j) -> double {
        return (i >= 0 && i < W && j >= 0 && j < H) ? double(occluder.at(i, j, 3)) : 0.0;
    };
    const auto sample = [&](double u, double v) {
        const double x = u - 0.5, y = v - 0.5;
        const double fi = std::floor(x), fj = std::floor(y);
        const int i = int(fi), j = int(fj);
        const double a = x - fi, b = y - fj;
        return (1 - a) * (1 - b) * texel(i, j) + a * (1 - b) * texel(i + 1, j) + (1 - a) * b * texel(i, j + 1) +
               a * b * texel(i + 1, j + 1);
    };

    for (int j = region.y0; j < region.y1; ++j)
        for (int i = region.x0; i < region.x1; ++i) {
            const double u = i + 0.5, v = j + 0.5;
            // Camera ray through the layer point of (u, v), meeting the ground plane.
            const V3 P{u - W / 2.0, H / 2.0 - v, 0};
            const V3 dir = P - C;
            const double den = dot(n, dir);
            if (den == 0) continue;
            const double t = dot(n, O - C) / den;
            if (!(t > 0)) continue;
            const V3 G = C + t * dir;
            if (!(G.z < D)) continue;
            const V3 g = G - s.shiftX * ex - s.shiftD * d;  // the unshifted shadow is looked up
            // The segment from g toward the light, crossing z = 0 strictly between.
            V3 Q;
            if (s.directional) {
                if (omega.z == 0) continue;
                const double tq = -g.z / omega.z;
                if (!(tq > 0)) continue;
                Q = g + tq * omega;
            } else {
                if (!((g.z < 0 && L.z > 0) || (g.z > 0 && L.z < 0))) continue;
                const double tq = g.z / (g.z - L.z);
                Q = g + tq * (L - g);
            }
            const double value = sample(Q.x + W / 2.0, H / 2.0 - Q.y);
            float* p = out.pixel(i, j);
            p[0] = p[1] = p[2] = p[3] = float(value);
        }
    return out;
}

// ---- Comparison ----------------------------------------------------------------------------------

struct Agreement {
    double iou = 1, meanAbsUnion = 0, maxAbs = 0;
    long nodeMask = 0, refMask = 0, unionCount = 0;
    double refMissedOutsideWindow = 0;  // the largest reference value outside the node's data window
    bool channelsEqual = true;
};

Agreement agree(const Image& node, const Image& ref, Box2i region)
{
    Agreement a;
    long inter = 0;
    double sumUnion = 0;
    for (int y = region.y0; y < region.y1; ++y)
        for (int x = region.x0; x < region.x1; ++x) {
            const double sn = node.at(x, y, 3), sr = ref.at(x, y, 3);
            for (int c = 0; c < 3; ++c)
                if (node.at(x, y, c) != node.at(x, y, 3)) a.channelsEqual = false;
            const bool mn = sn >= 0.5, mr = sr >= 0.5;
            a.nodeMask += mn;
            a.refMask += mr;
            inter += mn && mr;
            if (mn || mr) {
                ++a.unionCount;
                sumUnion += std::abs(sn - sr);
            }
            a.maxAbs = std::max(a.maxAbs, std::abs(sn - sr));
            if (!node.dataWindow().contains(x, y)) a.refMissedOutsideWindow = std::max(a.refMissedOutsideWindow, sr);
        }
    a.iou = a.unionCount ? double(inter) / double(a.unionCount) : 1.0;
    a.meanAbsUnion = a.unionCount ? sumUnion / double(a.unionCount) : 0.0;
    return a;
}

void report(const std::string& name, const Agreement& a)
{
    char line[256];
    std::snprintf(line, sizeof line, "%-34s IoU %.4f  mean|d| %.4f  max|d| %.3f  mask px node %ld ref %ld", name.c_str(), a.iou,
                  a.meanAbsUnion, a.maxAbs, a.nodeMask, a.refMask);
    std::cout << "[ shadow ] " << line << std::endl;
    ::testing::Test::RecordProperty(name + ".iou", std::to_string(a.iou));
    ::testing::Test::RecordProperty(name + ".mean_abs", std::to_string(a.meanAbsUnion));
}

constexpr double kMinIoU = 0.98, kMaxMeanAbs = 0.02;
constexpr long kVisible = 100;  // a case "has a visible shadow" with at least this many mask pixels

void expectAgreement(const Agreement& a, const std::string& name, bool mustBeVisible = true)
{
    EXPECT_GE(a.iou, kMinIoU) << name;
    EXPECT_LE(a.meanAbsUnion, kMaxMeanAbs) << name;
    EXPECT_TRUE(a.channelsEqual) << name << ": the output is s in all four channels";
    if (mustBeVisible) {
        EXPECT_GE(a.refMask, kVisible) << name << ": the case should show a shadow";
    }
}

struct CaseRun {
    ImagePtr node;
    Image ref;
    Agreement agreement;
};

// Runs the node on `occluder` (and `source`, if given) and compares with the reference.
CaseRun runCase(const Scene& s, const Image& occluder, int overscan = 0, const Image* source = nullptr, bool mustBeVisible = true)
{
    NodeHarness h("ShadowMapProject");
    h.input("occluder", occluder);
    if (source) h.input("source", *source);
    apply(h, s);
    CaseRun run;
    run.node = h.evaluate(1, overscan);
    const RefStats st = referenceStats(source ? *source : occluder);
    run.ref = referenceShadow(occluder, st, s, overscan);
    const Box2i region = occluder.frame().grown(overscan);
    run.agreement = agree(*run.node, run.ref, region);
    report(s.name, run.agreement);
    expectAgreement(run.agreement, s.name, mustBeVisible);
    EXPECT_EQ(run.node->frame(), occluder.frame()) << s.name;
    EXPECT_TRUE(region.contains(run.node->dataWindow())) << s.name << ": nothing beyond the request";
    return run;
}

bool allZero(const Image& img)
{
    const Box2i w = img.dataWindow();
    for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x)
            for (int c = 0; c < 4; ++c)
                if (img.at(x, y, c) != 0) return false;
    return true;
}

} // namespace

// ---- Agreement with the reference ----------------------------------------------------------------

TEST(ShadowMapProject, ReferenceItselfFollowsTheModel)
{
    // Sanity of the reference's own measurements on the main figure, by hand: the lowest opaque row
    // and the median column (the figure's body is centred on column 110, the arm pulls it right).
    const Image occ = mainFigure();
    const RefStats st = referenceStats(occ);
    EXPECT_GT(st.count, 1000);
    EXPECT_GE(st.jMax, 137);
    EXPECT_LE(st.jMax, 139);
    EXPECT_GT(st.medianU, 110);
    EXPECT_LT(st.medianU, 116);
    // Just above the ground line, under the feet, the receiver lies a little behind the layer and its
    // segment to the light passes through the feet: full shadow. Above the horizon there is no ground.
    Scene s;
    s.name = "sanity";
    const Image ref = referenceShadow(occ, st, s, 0);
    EXPECT_GT(ref.at(110, st.jMax, 3), 0.9f);
    EXPECT_EQ(ref.at(5, 5, 3), 0.0f);
}

TEST(ShadowMapProject, DefaultsMatchTheReference)
{
    Scene s;
    s.name = "defaults (az 30, el 45)";
    runCase(s, mainFigure());
}

TEST(ShadowMapProject, PointLightAzimuthsAndElevations)
{
    const Image occ = mainFigure();
    struct AzEl {
        double az, el;
        int pcf;
    };
    for (const AzEl c : {AzEl{0, 45, 1}, AzEl{0, 25, 0}, AzEl{75, 40, 1}, AzEl{105, 40, 1}, AzEl{-60, 30, 1}, AzEl{135, 50, 0},
                         AzEl{180, 45, 1}, AzEl{180, 60, 0}, AzEl{-150, 35, 1}, AzEl{30, 75, 1}}) {
        Scene s;
        s.azimuth = c.az;
        s.elevation = c.el;
        s.pcf = c.pcf;
        s.name = "point az " + std::to_string(int(c.az)) + " el " + std::to_string(int(c.el)) + " pcf " + std::to_string(c.pcf);
        runCase(s, occ);
    }
}

TEST(ShadowMapProject, LightDistance)
{
    Scene s;
    s.azimuth = 20;
    s.elevation = 50;
    s.lightDistance = 140;  // close: a strongly diverging shadow
    s.name = "point light_distance 140";
    runCase(s, mainFigure());
}

TEST(ShadowMapProject, LowLightThrowsTheShadowToTheHorizon)
{
    // The light is lower than the head: the rays through the head never reach the ground, the shadow
    // runs up to the horizon (and the node cannot bound it by casting the occluder's corners).
    for (const double az : {20.0, 160.0}) {
        Scene s;
        s.azimuth = az;
        s.elevation = 8;
        s.lightDistance = 300;
        s.pcf = 0;
        s.name = "low light az " + std::to_string(int(az)) + " el 8";
        runCase(s, mainFigure(), 20);
    }
}

TEST(ShadowMapProject, FilterAndResolution)
{
    const Image occ = mainFigure();
    for (const int pcf : {0, 2, 4}) {
        Scene s;
        s.azimuth = -45;
        s.elevation = 40;
        s.pcf = pcf;
        s.mapResolution = 4096;
        s.name = "map 4096 pcf " + std::to_string(pcf);
        runCase(s, occ);
    }
}

TEST(ShadowMapProject, AzimuthNinetyIsEdgeOn)
{
    // At azimuth 90 the point light lies in the layer plane: the layer is seen edge-on and casts (at
    // most) a line, which is the overhead case of the model, not this node's business. The node must
    // still agree with the reference (nothing, or next to nothing).
    Scene s;
    s.azimuth = 90;
    s.elevation = 40;
    s.name = "point az 90 (edge-on)";
    const CaseRun run = runCase(s, mainFigure(), 0, nullptr, /*mustBeVisible=*/false);
    EXPECT_LT(run.agreement.refMask, 10);
}

TEST(ShadowMapProject, DirectionalLight)
{
    const Image occ = mainFigure();
    struct AzEl {
        double az, el;
    };
    for (const AzEl c : {AzEl{30, 50}, AzEl{-20, 35}, AzEl{160, 45}, AzEl{110, 45}}) {
        Scene s;
        s.directional = true;
        s.azimuth = c.az;
        s.elevation = c.el;
        s.name = "directional az " + std::to_string(int(c.az)) + " el " + std::to_string(int(c.el));
        runCase(s, occ);
    }
}

TEST(ShadowMapProject, DirectionalLightIgnoresLightPosition)
{
    Scene s;
    s.directional = true;
    s.azimuth = 40;
    s.elevation = 50;
    s.lightPosition = V3{-300, 40, -90};  // the reference ignores it for a directional light
    Scene without = s;
    without.lightPosition.reset();
    s.name = "directional with light_position";
    without.name = "directional without light_position";
    const CaseRun a = runCase(s, mainFigure());
    const CaseRun b = runCase(without, mainFigure());
    EXPECT_LT(kage::testing::compare(*a.node, *b.node).maxAbs, 1e-6);
}

TEST(ShadowMapProject, Declination)
{
    const Image occ = mainFigure();
    {
        Scene s;  // rising toward a wall: the shadow climbs it
        s.declination = 45;
        s.azimuth = 20;
        s.elevation = 35;
        s.name = "declination 45";
        runCase(s, occ);
    }
    {
        Scene s;  // nearly a wall facing the viewer
        s.declination = 20;
        s.azimuth = 25;
        s.elevation = 30;
        s.name = "declination 20";
        runCase(s, occ);
    }
    {
        Scene s;
        s.declination = 60;
        s.azimuth = -40;
        s.elevation = 40;
        s.name = "declination 60";
        runCase(s, occ);
    }
    {
        Scene s;  // directional onto a wall
        s.declination = 60;
        s.directional = true;
        s.azimuth = 15;
        s.elevation = 30;
        s.name = "declination 60 directional";
        runCase(s, occ);
    }
    {
        Scene s;  // falling away behind: the camera must be high and near to see its upper side
        s.declination = 120;
        s.cameraDistance = 200;
        s.horizonRow = 0;
        s.azimuth = 10;
        s.elevation = 60;
        s.name = "declination 120 (light front)";
        runCase(s, occ);
    }
    {
        Scene s;
        s.declination = 120;
        s.cameraDistance = 200;
        s.horizonRow = 0;
        s.azimuth = 170;
        s.elevation = 50;
        s.name = "declination 120 (light behind)";
        runCase(s, occ);
    }
}

TEST(ShadowMapProject, Shift)
{
    const Image occ = mainFigure();
    Scene s;
    s.shiftX = 15;
    s.shiftD = 10;
    s.name = "shift (15, 10)";
    const CaseRun shifted = runCase(s, occ);
    Scene t = s;
    t.shiftX = -12;
    t.shiftD = -25;
    t.azimuth = 160;
    t.name = "shift (-12, -25) az 160";
    runCase(t, occ);
    Scene u = s;
    u.declination = 60;
    u.shiftX = 8;
    u.shiftD = 20;
    u.name = "shift (8, 20) declination 60";
    runCase(u, occ);
    // The shift really moves the shadow.
    Scene none = s;
    none.shiftX = none.shiftD = 0;
    none.name = "no shift";
    const CaseRun unshifted = runCase(none, occ);
    EXPECT_LT(kage::testing::maskIoU(*shifted.node, *unshifted.node, 3, 0.5), 0.8);
}

TEST(ShadowMapProject, ManualAndAutoGroundRow)
{
    const Image occ = mainFigure();
    const RefStats st = referenceStats(occ);
    // Auto is j_max + 1: setting that row by hand gives the very same image.
    Scene autoRow;
    autoRow.name = "ground_row auto";
    const CaseRun a = runCase(autoRow, occ);
    Scene same = autoRow;
    same.groundRow = st.jMax + 1;
    same.name = "ground_row = j_max + 1 by hand";
    const CaseRun b = runCase(same, occ);
    EXPECT_LT(kage::testing::compare(*a.node, *b.node).maxAbs, 1e-6);
    // Below the feet (the character floats above the ground line) and above them.
    Scene below = autoRow;
    below.groundRow = 150;
    below.name = "ground_row 150";
    runCase(below, occ);
    Scene above = autoRow;
    above.groundRow = 128.5;
    above.azimuth = -20;
    above.name = "ground_row 128.5";
    runCase(above, occ);
}

TEST(ShadowMapProject, CameraDistanceAndHorizonRow)
{
    const Image occ = mainFigure();
    Scene s;
    s.cameraDistance = 300;
    s.horizonRow = 30;
    s.name = "camera_distance 300 horizon 30";
    runCase(s, occ);
    Scene t;
    t.cameraDistance = 900;
    t.horizonRow = 100;
    t.azimuth = -35;
    t.elevation = 35;
    t.name = "camera_distance 900 horizon 100";
    runCase(t, occ);
}

TEST(ShadowMapProject, LightPositionOverridesAzimuth)
{
    const Image occ = mainFigure();
    Scene s;
    s.azimuth = 100;  // overridden
    s.elevation = 10;  // overridden
    s.lightPosition = V3{-140, 150, 180};
    s.name = "light_position (-140, 150, 180)";
    const CaseRun placed = runCase(s, occ);
    Scene t = s;
    t.lightPosition = V3{60, 120, -150};
    t.name = "light_position (60, 120, -150)";
    runCase(t, occ);
    Scene fromAngles = s;
    fromAngles.lightPosition.reset();
    fromAngles.name = "same angles without light_position";
    const CaseRun angles = runCase(fromAngles, occ, 0, nullptr, /*mustBeVisible=*/false);
    EXPECT_LT(kage::testing::maskIoU(*placed.node, *angles.node, 3, 0.5), 0.5) << "light_position must override the angles";
}

TEST(ShadowMapProject, SourceFixesGroundAndPivot)
{
    // The occluder (say, a simplified matte) reaches lower and further right than the raw source;
    // the ground row and the pivot come from the source.
    const Image source = mainFigure();
    std::vector<Ellipse> parts = figureParts(110, 140, 90);
    parts.push_back({140, 138, 14, 9});  // a blob that the raw source does not have
    const Image occ = drawShapes(kW, kH, parts);
    ASSERT_NE(referenceStats(source).jMax, referenceStats(occ).jMax);
    Scene s;
    s.azimuth = -25;
    s.name = "source input fixes ground/pivot";
    runCase(s, occ, 0, &source);
}

TEST(ShadowMapProject, OccluderOutsideTheFrameCastsNothing)
{
    // Texels outside the W x H grid are 0, even where the occluder's data window holds alpha there.
    Image occ = drawShapes(kW, kH, figureParts(110, 140, 90), Box2i{-30, -30, kW + 30, kH + 30});
    for (int y = -30; y < kH + 30; ++y)
        for (int x = -30; x < kW + 30; ++x)
            if (!occ.frame().contains(x, y) && (x < -10 || y > kH + 5 || x > kW + 10))
                for (int c = 0; c < 4; ++c) occ.pixel(x, y)[c] = 1;
    Scene s;
    s.azimuth = 120;
    s.elevation = 30;
    s.name = "junk outside the frame";
    runCase(s, occ, 20);
}

// ---- Properties --------------------------------------------------------------------------------

TEST(ShadowMapProject, LightBelowTheGroundCastsNothing)
{
    for (double el : {-30.0, -5.0}) {
        NodeHarness h("ShadowMapProject");
        h.input("occluder", mainFigure()).set("light_elevation", el);
        EXPECT_TRUE(allZero(*h.evaluate(1, 10))) << "elevation " << el;
        Scene s;
        s.elevation = el;
        EXPECT_TRUE(allZero(referenceShadow(mainFigure(), referenceStats(mainFigure()), s, 10)));
    }
    // A point light placed below the ground line, and a directional light from below.
    NodeHarness p("ShadowMapProject");
    p.input("occluder", mainFigure()).set("light_position", "[0, -120, 200]");
    EXPECT_TRUE(allZero(*p.evaluate()));
    NodeHarness d("ShadowMapProject");
    d.input("occluder", mainFigure()).set("light_type", "directional").set("light_elevation", -20);
    EXPECT_TRUE(allZero(*d.evaluate()));
}

TEST(ShadowMapProject, CameraSeeingTheUndersideGivesNothing)
{
    const Image occ = mainFigure();
    // A level ground seen from below: the horizon below the ground line puts the camera under it.
    {
        NodeHarness h("ShadowMapProject");
        h.input("occluder", occ).set("horizon_row", 150);
        EXPECT_TRUE(allZero(*h.evaluate()));
        Scene s;
        s.horizonRow = 150;
        EXPECT_TRUE(allZero(referenceShadow(occ, referenceStats(occ), s, 0)));
    }
    // A ground falling away (declination 120) seen from the default, low and far camera.
    {
        NodeHarness h("ShadowMapProject");
        h.input("occluder", occ).set("declination", 120).set("light_azimuth", 170);
        EXPECT_TRUE(allZero(*h.evaluate()));
        Scene s;
        s.declination = 120;
        s.azimuth = 170;
        EXPECT_TRUE(allZero(referenceShadow(occ, referenceStats(occ), s, 0)));
        // The same scene from a high, near camera does show a shadow.
        h.set("camera_distance", 200).set("horizon_row", 0);
        EXPECT_FALSE(allZero(*h.evaluate()));
    }
}

TEST(ShadowMapProject, SmallOccluderGivesASmallDataWindow)
{
    const int W = 480, H = 320;
    const Image occ = figure(W, H, 380, 280, 40);
    Scene s;
    s.elevation = 30;
    s.name = "small occluder";
    const CaseRun run = runCase(s, occ, 0, nullptr, /*mustBeVisible=*/false);
    EXPECT_GE(run.agreement.refMask, 40);
    const Box2i w = run.node->dataWindow();
    std::cout << "[ shadow ] small occluder: data window " << w.x0 << "," << w.y0 << " - " << w.x1 << "," << w.y1 << " ("
              << w.area() << " of " << W * H << " px)" << std::endl;
    EXPECT_FALSE(w.empty());
    EXPECT_LT(double(w.area()), 0.02 * W * H);
    EXPECT_EQ(run.agreement.refMissedOutsideWindow, 0.0);
}

TEST(ShadowMapProject, OverscanContinuesTheShadowBeyondTheFrame)
{
    // A light behind the character throws the shadow toward the viewer, out of the frame's bottom.
    const Image occ = mainFigure();
    Scene s;
    s.azimuth = 180;
    s.elevation = 35;
    s.name = "overscan 0";
    const CaseRun inFrame = runCase(s, occ, 0);
    s.name = "overscan 40";
    const CaseRun over = runCase(s, occ, 40);
    EXPECT_TRUE(occ.frame().contains(inFrame.node->dataWindow()));
    EXPECT_GT(over.node->dataWindow().y1, kH) << "the shadow continues below the frame";
    // The shadow is dark at the frame's last row and in the overscan rows beyond it.
    long lastRow = 0, beyond = 0;
    for (int x = -40; x < kW + 40; ++x) {
        lastRow += over.node->at(x, kH - 1, 3) >= 0.5f;
        for (int y = kH; y < kH + 40; ++y) beyond += over.node->at(x, y, 3) >= 0.5f;
    }
    EXPECT_GT(lastRow, 5);
    EXPECT_GT(beyond, 200);
    // Inside the frame the two requests agree.
    double worst = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) worst = std::max(worst, double(std::abs(over.node->at(x, y, 3) - inFrame.node->at(x, y, 3))));
    EXPECT_LT(worst, 1e-6);
}

TEST(ShadowMapProject, ReferenceFrameFixesTheGround)
{
    // Frames 1..5: the character jumps, rising 6 pixels a frame. The ground (auto) and the pivot stay
    // where frame 1 puts them, so the shadow detaches from the feet.
    const auto jump = [](double f) { return figure(kW, kH, 110, 140 - 6 * (f - 1), 90); };
    NodeHarness h("ShadowMapProject");
    h.input("occluder", jump, FrameRange{1, 5});
    const ImagePtr first = h.evaluate(1);
    const ImagePtr last = h.evaluate(5);

    const RefStats ref = referenceStats(jump(1));
    Scene s;
    s.name = "jump, frame 5 (reference frame 1)";
    const Image expected = referenceShadow(jump(5), ref, s, 0);
    const Agreement a = agree(*last, expected, Box2i{0, 0, kW, kH});
    report(s.name, a);
    expectAgreement(a, s.name);
    // What it would be if frame 5 fixed its own ground: clearly different.
    const Image wrong = referenceShadow(jump(5), referenceStats(jump(5)), s, 0);
    EXPECT_LT(kage::testing::maskIoU(*last, wrong, 3, 0.5), 0.9);

    // At the feet, frame 1's shadow touches the ground line; frame 5's has left it.
    const int groundRow = ref.jMax + 1;
    double touch1 = 0, touch5 = 0;
    for (int y = groundRow - 3; y <= groundRow; ++y)
        for (int x = 95; x < 126; ++x) {
            touch1 = std::max(touch1, double(first->at(x, y, 3)));
            touch5 = std::max(touch5, double(last->at(x, y, 3)));
        }
    EXPECT_GT(touch1, 0.9);
    EXPECT_EQ(touch5, 0.0);
}

TEST(ShadowMapProject, EmptyReferenceFrameIsAnErrorNamingIt)
{
    // Frames 7..9; frame 7 holds only faint alpha (< 0.5).
    const auto seq = [](double f) {
        if (f == 7) return kage::testing::filled(kW, kH, Box2i{100, 50, 120, 140}, 0.4f, 0.4f, 0.4f, 0.4f);
        return mainFigure();
    };
    NodeHarness h("ShadowMapProject");
    h.input("occluder", seq, FrameRange{7, 9});
    try {
        h.evaluate(9);
        FAIL() << "an empty reference frame must be an error";
    } catch (const kage::Error& e) {
        const std::string msg = e.what();
        std::cout << "[ shadow ] error: " << msg << std::endl;
        EXPECT_TRUE(std::regex_search(msg, std::regex("(^|[^0-9.])7([^0-9.]|$)"))) << msg;
    }
    // With the source connected, the source's reference frame is the one measured.
    NodeHarness g("ShadowMapProject");
    g.input("occluder", mainFigure()).input("source", seq, FrameRange{7, 9});
    EXPECT_THROW(g.evaluate(8), kage::Error);
    // A reference frame with the character is fine.
    h.set("reference_frame", 8);
    EXPECT_NO_THROW(h.evaluate(9));
}

TEST(ShadowMapProject, DeclinationOutsideTheOpenRangeIsAnError)
{
    for (double decl : {0.0, 180.0}) {
        try {
            NodeHarness h("ShadowMapProject");
            h.input("occluder", mainFigure());
            h.set("declination", decl);
            h.evaluate();
            ADD_FAILURE() << "declination " << decl << " must be an error";
        } catch (const kage::Error& e) {
            EXPECT_NE(std::string(e.what()).find("declination"), std::string::npos) << e.what();
        }
    }
}

TEST(ShadowMapProject, HashFollowsTheInputsAndParameters)
{
    NodeHarness a("ShadowMapProject");
    a.input("occluder", mainFigure());
    NodeHarness b("ShadowMapProject");
    b.input("occluder", mainFigure());  // an equal image, made again
    EXPECT_EQ(a.hash(), b.hash());
    const ImagePtr ia = a.evaluate(), ib = b.evaluate();
    EXPECT_EQ(kage::testing::imageHash(*ia), kage::testing::imageHash(*ib));
    const kage::Hash before = a.hash();
    // A second evaluation with nothing changed is a cache hit.
    a.evaluate();
    EXPECT_EQ(a.computeCount(), 1);
    a.set("light_azimuth", 40);
    EXPECT_NE(a.hash(), before);
    EXPECT_NE(kage::testing::imageHash(*a.evaluate()), kage::testing::imageHash(*ia));
    a.set("light_azimuth", 30);
    EXPECT_EQ(a.hash(), before);
    // The overscan asked for is part of what is computed.
    EXPECT_NE(a.hash(1, 8), a.hash(1, 0));
}
