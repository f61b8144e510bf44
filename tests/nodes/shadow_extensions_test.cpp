// ShadowMapProject past the paper (docs/shadow-extensions.md), held to an independent ray caster.
//
// The reference below is written from the extension's text alone (no node code, not
// nodes/shadow_geometry.h or nodes/shadow_receivers.h): each output pixel's camera ray (from the
// pinhole, or parallel along -z for camera_distance inf) meets the receivers: the ground plane, a
// wall, the faces of a box and of a step (each face a bounded rectangle of its own), a depth
// image's point, and the opaque pixels of the occluder layers; the nearest wins. From that point the
// segment toward the light crosses each occluder layer's plane (the layer scaled by (D - z) / D about
// the camera axis), sampling its alpha bilinearly; the layers combine as 1 - prod(1 - a). Walls,
// boxes and steps (and the ground) between a receiver point and the light leave it unlit. Fade and
// range weight each occluder point by its distance from the receiver; contact hardening averages the
// alpha over a disc about Q (200 samples); an area light is 288 samples of its disc; the casting
// shape (inflated, or the moment ellipse) is made by brute force. The node
// computes the same with shadow maps and must agree at the model's thresholds: IoU >= 0.98 on the
// masks s >= 0.5 and a mean absolute difference <= 0.02 over their union.
#include "core/error.h"
#include "core/image.h"
#include "core/image_io.h"
#include "graph/evaluator.h"
#include "graph/exec.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

using namespace kage;
using kage::testing::NodeHarness;

namespace {

// ---- Vector algebra for the reference ------------------------------------------------------------

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double length(V3 a) { return std::sqrt(dot(a, a)); }
double radians(double deg) { return deg * 3.14159265358979323846 / 180.0; }

// ---- Occluders -------------------------------------------------------------------------------------

struct Ellipse {
    double cu, cv, ru, rv;
};

// Premultiplied RGBA of the union of ellipses, 4 x 4 supersampled; data window their bounds.
Image drawShapes(int W, int H, const std::vector<Ellipse>& parts)
{
    Box2i bounds{};
    for (const Ellipse& e : parts)
        bounds = unite(bounds, Box2i{int(std::floor(e.cu - e.ru)) - 1, int(std::floor(e.cv - e.rv)) - 1, int(std::ceil(e.cu + e.ru)) + 1,
                                     int(std::ceil(e.cv + e.rv)) + 1});
    const Box2i frame{0, 0, W, H};
    Image img(frame, intersect(bounds, frame));
    const Box2i w = img.dataWindow();
    for (int j = w.y0; j < w.y1; ++j)
        for (int i = w.x0; i < w.x1; ++i) {
            int hits = 0;
            for (int b = 0; b < 4; ++b)
                for (int a = 0; a < 4; ++a) {
                    const double u = i + (a + 0.5) / 4, v = j + (b + 0.5) / 4;
                    hits += std::any_of(parts.begin(), parts.end(), [&](const Ellipse& e) {
                        const double x = (u - e.cu) / e.ru, y = (v - e.cv) / e.rv;
                        return x * x + y * y <= 1;
                    });
                }
            const float a = float(hits) / 16.0f;
            float* p = img.pixel(i, j);
            p[0] = 0.8f * a;
            p[1] = 0.6f * a;
            p[2] = 0.5f * a;
            p[3] = a;
        }
    return img;
}

Image figure(int W, int H, double cu, double feet, double h)
{
    return drawShapes(W, H, {{cu, feet - 0.36 * h, 0.17 * h, 0.36 * h}, {cu, feet - h + 0.14 * h, 0.14 * h, 0.14 * h},
                             {cu + 0.24 * h, feet - 0.52 * h, 0.16 * h, 0.05 * h}});
}

constexpr int kW = 240, kH = 160;
Image mainFigure() { return figure(kW, kH, 110, 140, 90); }

int lowestOpaqueRow(const Image& img)
{
    int j = -1;
    for (int y = 0; y < img.frameHeight(); ++y)
        for (int x = 0; x < img.frameWidth(); ++x)
            if (img.at(x, y, 3) >= 0.5f) j = y;
    return j;
}

double medianU(const Image& img)
{
    std::vector<double> us;
    for (int y = 0; y < img.frameHeight(); ++y)
        for (int x = 0; x < img.frameWidth(); ++x)
            if (img.at(x, y, 3) >= 0.5f) us.push_back(x + 0.5);
    std::sort(us.begin(), us.end());
    const size_t n = us.size();
    return n % 2 ? us[n / 2] : 0.5 * (us[n / 2 - 1] + us[n / 2]);
}

// ---- A case ----------------------------------------------------------------------------------------

struct WallSpec {
    double distance = 60, angle = 0, height = INFINITY;
};
struct BoxSpec {
    double cx = 0, cb = 40, width = 60, depth = 40, height = 30;
};
struct StepSpec {
    double distance = 30, height = 20;
};

struct Case {
    std::string name;
    double D = 3.0 * kH;  // inf: orthographic
    double horizonRow = kH / 2.0;
    double declination = 90;
    std::optional<double> groundRow;  // nothing: auto
    double shiftX = 0, shiftD = 0;
    bool directional = false;
    double azimuth = 30, elevation = 45, lightDistance = 2.0 * kH;
    bool ground = true;
    std::optional<WallSpec> wall;
    std::optional<BoxSpec> box;
    std::optional<StepSpec> step;
    const Image* depth = nullptr;  // world z in R
    const Image* other = nullptr;
    double otherDepth = -60;
    double mainDepth = 0;  // the character's own depth
    std::vector<std::pair<const Image*, double>> more;  // other_2, other_3 and their depths
    // The overhead case forced on with this many virtual lights (0: overhead off).
    int overheadLights = 0;
    int mapResolution = 2048;
    const Image* matte = nullptr;
    std::optional<double> fade, range;
    int pcf = 1;
    std::optional<double> bias;
    double lightRadius = 0, contactSoftness = 0, softRadius = 0;
    int softSamples = 32;
    bool ellipse = false;
    bool contact = false;  // shape contact
    std::optional<double> contactHeight;  // nothing: auto
    double inflate = 0;
    double transmission = 0;
};

// ---- The occluder's shape, by brute force --------------------------------------------------------

// The silhouette (alpha >= 0.5, nothing beyond the frame) moved out by r: alpha clamp(r - sd + 0.5),
// sd the distance from the pixel's centre to the nearest centre on the other side, less 0.5,
// positive outside. Searched within |r| + 2 pixels; beyond that the pixel is fully in or out.
Image inflateByHand(const Image& occ, double r)
{
    const int W = occ.frameWidth(), H = occ.frameHeight();
    const auto in = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H && occ.at(x, y, 3) >= 0.5f; };
    Image out(Box2i{0, 0, W, H}, Box2i{0, 0, W, H});
    const int reach = int(std::ceil(std::abs(r))) + 2;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const bool self = in(x, y);
            double best = INFINITY;
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dx = -reach; dx <= reach; ++dx)
                    if (in(x + dx, y + dy) != self) best = std::min(best, std::hypot(double(dx), double(dy)));
            const double sd = self ? -(best - 0.5) : best - 0.5;
            const float a = float(std::clamp(r - sd + 0.5, 0.0, 1.0));
            float* p = out.pixel(x, y);
            p[0] = p[1] = p[2] = p[3] = a;
        }
    return out;
}

// The ellipse of the alpha's centroid and second moments, (x - m)^T C^-1 (x - m) <= 4, 4 x 4 samples,
// of the rows from y0 down.
Image ellipseByHand(const Image& occ, int y0 = 0)
{
    const int W = occ.frameWidth(), H = occ.frameHeight();
    double m = 0, su = 0, sv = 0;
    for (int y = y0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double a = occ.at(x, y, 3);
            m += a;
            su += a * (x + 0.5);
            sv += a * (y + 0.5);
        }
    const double cu = su / m, cv = sv / m;
    double a11 = 0, a12 = 0, a22 = 0;
    for (int y = y0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double a = occ.at(x, y, 3);
            a11 += a * (x + 0.5 - cu) * (x + 0.5 - cu) / m;
            a12 += a * (x + 0.5 - cu) * (y + 0.5 - cv) / m;
            a22 += a * (y + 0.5 - cv) * (y + 0.5 - cv) / m;
        }
    const double det = a11 * a22 - a12 * a12;
    Image out(Box2i{0, 0, W, H}, Box2i{0, 0, W, H});
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            int hits = 0;
            for (int b = 0; b < 4; ++b)
                for (int a = 0; a < 4; ++a) {
                    const double du = x + (a + 0.5) / 4 - cu, dv = y + (b + 0.5) / 4 - cv;
                    hits += (a22 * du * du - 2 * a12 * du * dv + a11 * dv * dv) / det <= 4;
                }
            float* p = out.pixel(x, y);
            p[0] = p[1] = p[2] = p[3] = float(hits) / 16.0f;
        }
    return out;
}

// The moment ellipse of the contact: the rows whose centres lie within `height` of the bottom of
// the lowest row with alpha >= 0.5; auto height: a fifth of the rows from the highest such row to it.
Image contactByHand(const Image& occ, std::optional<double> height)
{
    int top = -1, bottom = -1;
    for (int y = 0; y < occ.frameHeight(); ++y)
        for (int x = 0; x < occ.frameWidth(); ++x)
            if (occ.at(x, y, 3) >= 0.5f) {
                if (top < 0) top = y;
                bottom = y;
            }
    const double h = height.value_or((bottom + 1 - top) / 5.0);
    int y0 = 0;
    while (y0 + 0.5 < bottom + 1 - h) ++y0;
    return ellipseByHand(occ, y0);
}

std::string num(double x)
{
    if (std::isinf(x)) return "\"inf\"";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return buf;
}

NodeHarness& apply(NodeHarness& h, const Case& c, const Image& occ)
{
    h.input("occluder", occ);
    if (c.D != 3.0 * kH) h.set("camera_distance", num(c.D));
    if (c.horizonRow != kH / 2.0) h.set("horizon_row", c.horizonRow);
    if (c.declination != 90) h.set("declination", c.declination);
    if (c.groundRow) h.set("ground_row", *c.groundRow);
    if (c.shiftX != 0 || c.shiftD != 0) h.set("shift", "[" + num(c.shiftX) + ", " + num(c.shiftD) + "]");
    if (c.directional) h.set("light_type", "directional");
    h.set("light_azimuth", c.azimuth).set("light_elevation", c.elevation).set("light_distance", c.lightDistance);
    // Unless a case asks for it, never the overhead case, so that an edge-on layer is not one.
    if (c.overheadLights > 0) h.set("overhead", "on").set("overhead_lights", c.overheadLights);
    else h.set("overhead", "off");
    if (!c.ground) h.set("ground", "false");
    if (c.wall) {
        h.set("wall", "true").set("wall_distance", c.wall->distance).set("wall_angle", c.wall->angle);
        if (!std::isinf(c.wall->height)) h.set("wall_height", c.wall->height);
    }
    if (c.box)
        h.set("box", "true")
            .set("box_center", "[" + num(c.box->cx) + ", " + num(c.box->cb) + "]")
            .set("box_size", "[" + num(c.box->width) + ", " + num(c.box->depth) + ", " + num(c.box->height) + "]");
    if (c.step) h.set("step", "true").set("step_distance", c.step->distance).set("step_height", c.step->height);
    if (c.depth) h.input("receiver_depth", *c.depth);
    if (c.other) h.input("other", *c.other).set("other_depth", c.otherDepth);
    if (c.mainDepth != 0) h.set("depth", c.mainDepth);
    for (size_t k = 0; k < c.more.size(); ++k) {
        const std::string port = "other_" + std::to_string(k + 2);
        h.input(port, *c.more[k].first).set(port + "_depth", c.more[k].second);
    }
    if (c.matte) h.input("receiver_matte", *c.matte);
    if (c.fade) h.set("fade", *c.fade);
    if (c.range) h.set("range", *c.range);
    h.set("pcf_radius", c.pcf);
    if (c.mapResolution != 2048) h.set("map_resolution", c.mapResolution);
    if (c.bias) h.set("bias", *c.bias);
    if (c.lightRadius > 0) h.set("light_radius", c.lightRadius);
    if (c.contactSoftness > 0) h.set("contact_softness", c.contactSoftness);
    if (c.softRadius > 0) h.set("soft_radius", c.softRadius);
    if (c.softSamples != 32) h.set("soft_samples", c.softSamples);
    if (c.ellipse) h.set("shape", "ellipse");
    if (c.contact) h.set("shape", "contact");
    if (c.contactHeight) h.set("contact_height", *c.contactHeight);
    if (c.inflate != 0) h.set("inflate", c.inflate);
    if (c.transmission != 0) h.set("transmission", c.transmission);
    return h;
}

// ---- The reference ---------------------------------------------------------------------------------

struct Hit {
    double z = -INFINITY;
    V3 p;
    std::optional<V3> normal;  // toward the camera
    bool receives = true, ground = false;
    int layer = -1;
};

struct Reference {
    const Case& c;
    const Image& occ;
    int W = kW, H = kH;
    double cy = 0, yg = 0;
    V3 O, ex{1, 0, 0}, d, n, L, omega;
    bool ortho = false;
    // The occluder layers: as drawn (they receive), as they cast (ellipse and inflation applied),
    // and their depths; the character first.
    struct Layer {
        const Image* drawn;
        Image cast;
        double z;
    };
    std::vector<Layer> layers;
    V3 pivot;

    Reference(const Case& cs, const Image& o) : c(cs), occ(o)
    {
        const auto shape = [&](const Image& drawn) {
            Image img = c.ellipse ? ellipseByHand(drawn) : c.contact ? contactByHand(drawn, c.contactHeight) : drawn;
            return c.inflate != 0 ? inflateByHand(img, c.inflate) : img;
        };
        layers.push_back({&occ, shape(occ), c.mainDepth});
        if (c.other) layers.push_back({c.other, shape(*c.other), c.otherDepth});
        for (const auto& [img, z] : c.more) layers.push_back({img, shape(*img), z});
        W = occ.frameWidth();
        H = occ.frameHeight();
        ortho = std::isinf(c.D);
        cy = H / 2.0 - c.horizonRow;
        const double th = radians(c.declination);
        d = c.declination == 90 ? V3{0, 0, -1} : V3{0, std::cos(th), -std::sin(th)};
        n = c.declination == 90 ? V3{0, 1, 0} : V3{0, std::sin(th), std::cos(th)};
        // The ground passes under the character's feet at its depth: through the point seen at
        // the ground row on the character's layer, along the receding direction.
        const double row = c.groundRow.value_or(lowestOpaqueRow(occ) + 1);
        const V3 feet = at(medianU(occ), row, c.mainDepth);
        const double back = c.mainDepth / std::sin(th);  // along d from the feet's line to z = 0
        yg = feet.y + back * d.y;
        O = {0, yg, 0};
        const double phi = radians(c.azimuth), eps = radians(c.elevation);
        omega = {std::cos(eps) * std::sin(phi), std::sin(eps), std::cos(eps) * std::cos(phi)};
        pivot = feet;
        L = pivot + c.lightDistance * omega;
    }

    double scale(double z) const { return ortho ? 1.0 : (c.D - z) / c.D; }
    // The point at depth z seen at image (u, v).
    V3 at(double u, double v, double z) const
    {
        const double s = scale(z);
        return {s * (u - W / 2.0), cy + s * (H / 2.0 - v - cy), z};
    }

    // A rectangle face of a primitive in the ground frame: origin + s e1 + t e2, s in [s0, s1],
    // t in [t0, t1], outward normal `out`.
    struct Face {
        V3 origin, e1, e2, out;
        double s0, s1, t0, t1;
    };
    // Ground-frame point (a, b, h).
    V3 gp(double a, double b, double h) const { return O + a * ex + b * d + h * n; }

    std::vector<Face> faces() const
    {
        std::vector<Face> f;
        const V3 zero{0, 0, 0};
        if (c.box) {
            const BoxSpec& b = *c.box;
            const double a0 = b.cx - b.width / 2, a1 = b.cx + b.width / 2, b0 = b.cb - b.depth / 2, b1 = b.cb + b.depth / 2;
            f.push_back({gp(0, 0, b.height), ex, d, n, a0, a1, b0, b1});               // top
            f.push_back({gp(0, 0, 0), ex, d, zero - n, a0, a1, b0, b1});               // bottom
            f.push_back({gp(0, b0, 0), ex, n, zero - d, a0, a1, 0, b.height});         // front (toward the viewer on a level ground)
            f.push_back({gp(0, b1, 0), ex, n, d, a0, a1, 0, b.height});                // back
            f.push_back({gp(a0, 0, 0), d, n, zero - ex, b0, b1, 0, b.height});         // left
            f.push_back({gp(a1, 0, 0), d, n, ex, b0, b1, 0, b.height});                // right
        }
        if (c.step) {
            const StepSpec& s = *c.step;
            f.push_back({gp(0, 0, s.height), ex, d, n, -INFINITY, INFINITY, s.distance, INFINITY});  // tread
            f.push_back({gp(0, s.distance, 0), ex, n, zero - d, -INFINITY, INFINITY, 0, s.height});    // riser
        }
        return f;
    }

    Hit nearest(double u, double v, const std::vector<Face>& fs, int i, int j) const
    {
        V3 origin, dir;
        double tmin;
        if (ortho) {
            origin = {u - W / 2.0, H / 2.0 - v, 0};
            dir = {0, 0, -1};
            tmin = -INFINITY;
        } else {
            origin = {0, cy, c.D};
            dir = V3{u - W / 2.0, H / 2.0 - v, 0} - origin;
            tmin = 0;
        }
        Hit best = first(origin, dir, tmin, INFINITY, fs);
        const auto offer = [&](const Hit& h) {
            if (h.z > best.z) best = h;
        };
        if (c.depth && c.depth->dataWindow().contains(i, j)) {
            const double z = c.depth->at(i, j, 0);
            if (std::isfinite(z) && (ortho || z < c.D)) {
                Hit h;
                h.p = at(u, v, z);
                h.z = z;
                offer(h);
            }
        }
        if (layers.size() > 1)
            for (size_t k = 0; k < layers.size(); ++k)
                if (layers[k].drawn->at(i, j, 3) >= 0.5f) {
                    Hit h;
                    h.p = at(u, v, layers[k].z);
                    h.z = layers[k].z;
                    h.layer = int(k);
                    offer(h);
                }
        return best;
    }

    // Whether a wall, box or step face lies on the segment from a receiver point to the light.
    bool shaded(V3 p, const std::vector<Face>& fs, V3 L, V3 omega) const
    {
        if (!c.wall && fs.empty()) return false;
        const V3 dir = c.directional ? omega : L - p;
        const double len = length(dir);
        const Hit h = first(p, dir, 1e-3 / len, c.directional ? INFINITY : 1.0, fs, /*anyFace=*/true);
        return std::isfinite(h.z);
    }

    // The first surface along origin + t dir, tmin < t < tmax, by its t; `anyFace`: faces seen
    // from either side (for shading; a solid's outward faces suffice for what the camera sees).
    Hit first(V3 origin, V3 dir, double tmin, double tmax, const std::vector<Face>& fs, bool anyFace = false) const
    {
        Hit best;
        double bestT = INFINITY;
        const auto offer = [&](double t, const Hit& h) {
            if (t < bestT && t < tmax) {
                bestT = t;
                best = h;
            }
        };
        const auto plane = [&](V3 normal, V3 point) -> std::optional<double> {
            const double den = dot(normal, dir);
            if (den == 0) return std::nullopt;
            const double t = dot(normal, point - origin) / den;
            if (!(t > tmin)) return std::nullopt;
            return t;
        };
        if (c.ground)
            if (auto t = plane(n, O)) {
                Hit h;
                h.p = origin + *t * dir;
                h.z = h.p.z;
                h.normal = n;
                h.ground = true;
                h.receives = ortho ? n.z > 0 : dot(n, origin - O) > 0;
                offer(*t, h);
            }
        if (c.wall) {
            const double a = radians(c.wall->angle);
            const V3 along = std::cos(a) * ex + std::sin(a) * d;
            V3 w = cross(along, n);
            const V3 foot = O + c.wall->distance * d;
            if (auto t = plane(w, foot)) {
                Hit h;
                h.p = origin + *t * dir;
                const double ht = dot(n, h.p - O);
                if (ht >= 0 && ht <= c.wall->height) {
                    if (dot(w, dir) > 0) w = V3{0, 0, 0} - w;
                    h.z = h.p.z;
                    h.normal = w;
                    offer(*t, h);
                }
            }
        }
        for (const Face& f : fs) {
            if (!anyFace && !(dot(f.out, dir) < 0)) continue;  // a solid's face is seen from outside only
            if (auto t = plane(f.out, f.origin)) {
                const V3 p = origin + *t * dir;
                const double s = dot(p - f.origin, f.e1), tt = dot(p - f.origin, f.e2);
                if (s >= f.s0 && s <= f.s1 && tt >= f.t0 && tt <= f.t1) {
                    Hit h;
                    h.p = p;
                    h.z = p.z;
                    h.normal = f.out;
                    offer(*t, h);
                }
            }
        }
        return best;
    }

    double sample(const Image& img, double u, double v, int channel = 3) const
    {
        const auto texel = [&](int i, int j) -> double { return (i >= 0 && i < W && j >= 0 && j < H) ? double(img.at(i, j, channel)) : 0.0; };
        const double x = u - 0.5, y = v - 0.5;
        const int i = int(std::floor(x)), j = int(std::floor(y));
        const double a = x - i, b = y - j;
        return (1 - a) * (1 - b) * texel(i, j) + a * (1 - b) * texel(i + 1, j) + (1 - a) * b * texel(i, j + 1) + a * b * texel(i + 1, j + 1);
    }

    struct LightSample {
        V3 L, omega;
        int group;  // the virtual light it belongs to (0 without the overhead case)
    };

    // The light's samples: the light itself, or an area light's disc (radius light_radius, facing
    // the pivot) as 12 rings of 24, each sample standing for an equal area. In the overhead case
    // each of the N virtual lights, L + spread (cos a_k, 0, sin a_k) with a_k = (2k + 1) 180 / N and
    // spread light_distance tan(10 degrees), is such a light (a directional one tilted by
    // tan(10 degrees) (cos a_k, 0, sin a_k)).
    std::vector<LightSample> lightSamples() const
    {
        std::vector<LightSample> out;
        const auto disc = [&](V3 Lk, V3 omk, int group) {
            if (!(c.lightRadius > 0)) {
                out.push_back({Lk, omk, group});
                return;
            }
            const V3 axis = c.directional ? omk : Lk - pivot;
            const V3 w = (1.0 / length(axis)) * axis;
            V3 e1 = cross(V3{0, 1, 0}, w);
            e1 = (1.0 / length(e1)) * e1;
            const V3 e2 = cross(w, e1);
            for (int ring = 0; ring < 12; ++ring)
                for (int k = 0; k < 24; ++k) {
                    const double r = c.lightRadius * std::sqrt((ring + 0.5) / 12.0), a = 2 * 3.14159265358979323846 * (k + 0.5 * (ring % 2)) / 24.0;
                    const V3 off = r * std::cos(a) * e1 + r * std::sin(a) * e2;
                    const V3 om = c.lightDistance * omk + off;
                    out.push_back({Lk + off, (1.0 / length(om)) * om, group});
                }
        };
        if (c.overheadLights == 0) {
            disc(L, omega, 0);
            return out;
        }
        const double tilt = std::tan(radians(10));
        for (int k = 0; k < c.overheadLights; ++k) {
            const double a = radians((2 * k + 1) * 180.0 / c.overheadLights);
            const V3 off{std::cos(a), 0, std::sin(a)};
            const V3 om = omega + tilt * off;
            disc(L + c.lightDistance * tilt * off, (1.0 / length(om)) * om, k);
        }
        return out;
    }

    // What layer k stops of channel c at Q with transmission: 1 - tau kappa_c of its alpha, kappa_c
    // the layer's own colour there, unpremultiplied (bilinear colour over bilinear alpha, clamped).
    double stops(int k, V3 Q, int channel) const
    {
        const Layer& l = layers[size_t(k)];
        const double sc = scale(l.z), u = Q.x / sc + W / 2.0, v = H / 2.0 - cy - (Q.y - cy) / sc;
        const double a = sample(*l.drawn, u, v);
        const double kappa = a > 0 ? std::clamp(sample(*l.drawn, u, v, channel) / a, 0.0, 1.0) : 0.0;
        return 1 - c.transmission * kappa;
    }

    // The occluder alpha that the point Q of layer k casts at g: bilinear at Q, or with
    // contact_softness its mean over the disc of radius contact_softness |g - Q| about Q (10 rings
    // of 20 equal-area samples).
    double cast(int k, V3 Q, V3 g) const
    {
        const double sc = scale(layers[size_t(k)].z);
        const auto at = [&](V3 q) { return sample(layers[size_t(k)].cast, q.x / sc + W / 2.0, H / 2.0 - cy - (q.y - cy) / sc); };
        if (!(c.contactSoftness > 0 || c.softRadius > 0)) return at(Q);
        const double radius = c.softRadius + c.contactSoftness * length(g - Q);
        double sum = 0;
        for (int ring = 0; ring < 10; ++ring)
            for (int a = 0; a < 20; ++a) {
                const double r = radius * std::sqrt((ring + 0.5) / 10.0), t = 2 * 3.14159265358979323846 * (a + 0.5 * (ring % 2)) / 20.0;
                sum += at(Q + V3{r * std::cos(t), r * std::sin(t), 0});
            }
        return sum / 200.0;
    }

    // With transmission, render() also fills this: s - s_c in RGB, the light let through.
    mutable Image light;

    Image render() const
    {
        const Box2i frame{0, 0, W, H};
        Image out(frame, frame);
        light = Image(frame, frame);
        const std::vector<Face> fs = faces();
        const int count = int(layers.size());
        const auto samples = lightSamples();
        const int groups = std::max(1, c.overheadLights);
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W; ++i) {
                const double u = i + 0.5, v = j + 0.5;
                const Hit h = nearest(u, v, fs, i, j);
                std::vector<double> sum(size_t(groups), 0.0), sumC(3 * size_t(groups), 0.0);
                std::vector<int> counted(size_t(groups), 0);
                for (const auto& [Ls, om, group] : samples) {
                    const bool lit = !h.normal || (c.directional ? dot(*h.normal, om) > 0 : dot(*h.normal, Ls - h.p) > 0);
                    if (!(std::isfinite(h.z) && h.receives && lit && !shaded(h.p, fs, Ls, om))) continue;
                    const V3 g = h.ground ? h.p - c.shiftX * ex - c.shiftD * d : h.p;
                    double through = 1, throughC[3] = {1, 1, 1};
                    bool crosses = false;
                    for (int k = 0; k < count; ++k) {
                        if (k == h.layer) continue;
                        const double zk = layers[size_t(k)].z;
                        V3 Q;
                        if (c.directional) {
                            if (om.z == 0) continue;
                            const double t = (zk - g.z) / om.z;
                            if (!(t > 0)) continue;
                            Q = g + t * om;
                        } else {
                            if (!((g.z - zk) * (Ls.z - zk) < 0)) continue;
                            Q = g + ((zk - g.z) / (Ls.z - g.z)) * (Ls - g);
                        }
                        crosses = true;
                        double a = cast(k, Q, g);
                        const double dist = length(Q - g);
                        if (c.range && dist > *c.range) a = 0;
                        if (c.fade) a *= std::max(0.0, 1 - dist / *c.fade);
                        through *= 1 - a;
                        for (int ch = 0; ch < 3; ++ch) throughC[ch] *= 1 - a * stops(k, Q, ch);
                    }
                    // A virtual light counts only from the other side of some occluder's plane.
                    if (c.overheadLights > 0 && !crosses) continue;
                    sum[size_t(group)] += 1 - through;
                    for (int ch = 0; ch < 3; ++ch) sumC[3 * size_t(group) + size_t(ch)] += 1 - throughC[ch];
                    ++counted[size_t(group)];
                }
                double total = 0, totalC[3] = {0, 0, 0};
                int lights = 0;
                for (int k = 0; k < groups; ++k)
                    if (counted[size_t(k)]) {
                        total += sum[size_t(k)] / counted[size_t(k)];
                        for (int ch = 0; ch < 3; ++ch) totalC[ch] += sumC[3 * size_t(k) + size_t(ch)] / counted[size_t(k)];
                        ++lights;
                    }
                double s = lights ? total / lights : 0.0;
                const double m = c.matte ? c.matte->at(i, j, 3) : 1.0;
                for (int ch = 0; ch < 3; ++ch) light.pixel(i, j)[ch] = float(m * (s - (lights ? totalC[ch] / lights : 0.0)));
                if (c.matte) s *= c.matte->at(i, j, 3);
                float* p = out.pixel(i, j);
                p[0] = p[1] = p[2] = p[3] = float(s);
            }
        return out;
    }
};

// ---- Comparison ------------------------------------------------------------------------------------

struct Agreement {
    double iou = 1, meanAbs = 0;
    long nodeMask = 0, refMask = 0;
};

// The masks are s >= level: 0.5, or in the overhead case the model's 1 / (2N).
Agreement agree(const Image& node, const Image& ref, double level = 0.5)
{
    Agreement a;
    long inter = 0, uni = 0;
    double sum = 0;
    for (int y = 0; y < ref.frameHeight(); ++y)
        for (int x = 0; x < ref.frameWidth(); ++x) {
            const double sn = node.at(x, y, 3), sr = ref.at(x, y, 3);
            const bool mn = sn >= level, mr = sr >= level;
            a.nodeMask += mn;
            a.refMask += mr;
            inter += mn && mr;
            if (mn || mr) {
                ++uni;
                sum += std::abs(sn - sr);
            }
        }
    a.iou = uni ? double(inter) / double(uni) : 1.0;
    a.meanAbs = uni ? sum / double(uni) : 0.0;
    return a;
}

struct CaseRun {
    ImagePtr node;
    Image ref;
    Agreement agreement;
};

// Runs the node and the reference on a case and holds them to the thresholds.
CaseRun check(const Case& c, const Image& occ = mainFigure(), bool mustBeVisible = true)
{
    NodeHarness h("ShadowMapProject");
    apply(h, c, occ);
    CaseRun r;
    r.node = h.evaluate();
    r.ref = Reference(c, occ).render();
    r.agreement = agree(*r.node, r.ref, c.overheadLights > 0 ? 1.0 / (2 * c.overheadLights) : 0.5);
    std::printf("[ shadow+ ] %-40s IoU %.4f  mean|d| %.4f  mask px node %ld ref %ld\n", c.name.c_str(), r.agreement.iou, r.agreement.meanAbs,
                r.agreement.nodeMask, r.agreement.refMask);
    EXPECT_GE(r.agreement.iou, 0.98) << c.name;
    EXPECT_LE(r.agreement.meanAbs, 0.02) << c.name;
    if (mustBeVisible) {
        EXPECT_GE(r.agreement.refMask, 100) << c.name << ": the case should show a shadow";
    }
    return r;
}

bool allZero(const Image& img)
{
    const Box2i w = img.dataWindow();
    for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x)
            if (img.at(x, y, 3) != 0) return false;
    return true;
}

// Mask pixels (s >= 0.5) of `a` where `b` has none: the shadow that a receiver added.
long maskGained(const Image& a, const Image& b)
{
    long n = 0;
    for (int y = 0; y < a.frameHeight(); ++y)
        for (int x = 0; x < a.frameWidth(); ++x) n += a.at(x, y, 3) >= 0.5f && b.at(x, y, 3) < 0.5f;
    return n;
}

ImagePtr groundOnly(Case c, const Image& occ = mainFigure())
{
    c.wall.reset();
    c.box.reset();
    c.step.reset();
    NodeHarness h("ShadowMapProject");
    apply(h, c, occ);
    return h.evaluate();
}

} // namespace

// ---- The seam: the extended path with nothing extra is the paper's path ---------------------------

TEST(ShadowExtensions, ExtendedPathWithNothingExtraIsThePapersCast)
{
    // range set far beyond the scene sends the node down its general receiver path; the result must
    // be the ground-only cast's, texel for texel.
    for (const double az : {30.0, -50.0, 160.0}) {
        Case c;
        c.azimuth = az;
        NodeHarness plain("ShadowMapProject");
        apply(plain, c, mainFigure());
        NodeHarness general("ShadowMapProject");
        c.range = 1e9;
        apply(general, c, mainFigure());
        const ImagePtr a = plain.evaluate(), b = general.evaluate();
        EXPECT_LT(kage::testing::compare(*a, *b).maxAbs, 1e-6) << az;
        EXPECT_FALSE(allZero(*a));
    }    // The overhead case (virtual lights, mean and union, point and directional) and a declined,
    // shifted ground take the same path through the general code.
    struct Variant {
        std::string name;
        std::function<void(NodeHarness&)> set;
    };
    const std::vector<Variant> variants{
        {"overhead mean", [](NodeHarness& h) { h.set("light_elevation", 89); }},
        {"overhead union 6", [](NodeHarness& h) { h.set("light_elevation", 89).set("overhead_combine", "union").set("overhead_lights", 6); }},
        {"overhead directional", [](NodeHarness& h) { h.set("light_elevation", 89).set("light_type", "directional"); }},
        {"declined and shifted", [](NodeHarness& h) { h.set("declination", 60).set("shift", "[10, 5]").set("light_azimuth", -30); }},
    };
    for (const Variant& v : variants) {
        NodeHarness plain("ShadowMapProject"), general("ShadowMapProject");
        plain.input("occluder", mainFigure());
        general.input("occluder", mainFigure()).set("range", 1e9);
        v.set(plain);
        v.set(general);
        const ImagePtr a = plain.evaluate(), b = general.evaluate();
        EXPECT_LT(kage::testing::compare(*a, *b).maxAbs, 1e-6) << v.name;
        EXPECT_FALSE(allZero(*a)) << v.name;
    }
}

// ---- Orthographic camera -------------------------------------------------------------------------

TEST(ShadowExtensions, OrthographicCameraMatchesTheReference)
{
    struct C {
        double decl, az, el;
        bool dir;
    };
    for (const C k : {C{45, 20, 35, false}, C{30, -30, 40, false}, C{60, 15, 30, true}, C{45, 160, 50, false}}) {
        Case c;
        c.D = INFINITY;
        c.declination = k.decl;
        c.azimuth = k.az;
        c.elevation = k.el;
        c.directional = k.dir;
        c.name = "ortho decl " + std::to_string(int(k.decl)) + " az " + std::to_string(int(k.az)) + (k.dir ? " directional" : "");
        check(c);
    }
}

TEST(ShadowExtensions, OrthographicIsTheLimitOfAFarPinhole)
{
    Case ortho;
    ortho.D = INFINITY;
    ortho.declination = 45;
    ortho.azimuth = 20;
    ortho.elevation = 35;
    Case far = ortho;
    far.D = 1e7;
    NodeHarness a("ShadowMapProject"), b("ShadowMapProject"), near("ShadowMapProject");
    apply(a, ortho, mainFigure());
    apply(b, far, mainFigure());
    Case close = ortho;
    close.D = 300;
    apply(near, close, mainFigure());
    const ImagePtr ia = a.evaluate(), ib = b.evaluate(), ic = near.evaluate();
    EXPECT_GE(kage::testing::maskIoU(*ia, *ib, 3, 0.5), 0.995);
    EXPECT_LT(kage::testing::maskIoU(*ia, *ic, 3, 0.5), 0.95) << "a near camera differs from the orthographic one";
}

TEST(ShadowExtensions, OrthographicSeesALevelGroundEdgeOn)
{
    // Parallel rays along -z graze a level ground: it shows nothing (the reference agrees), while a
    // wall facing the camera does take the shadow.
    Case c;
    c.D = INFINITY;
    c.name = "ortho level ground";
    const CaseRun r = check(c, mainFigure(), false);
    EXPECT_TRUE(allZero(*r.node));
    EXPECT_EQ(r.agreement.refMask, 0);
    Case w = c;
    w.wall = WallSpec{40};
    w.azimuth = 20;
    w.elevation = 20;
    w.name = "ortho wall";
    check(w);
}

// ---- Receiver primitives ---------------------------------------------------------------------------

TEST(ShadowExtensions, WallTakesTheShadow)
{
    // A light in front and low: the shadow runs back along the floor and climbs the wall.
    Case c;
    c.azimuth = 15;
    c.elevation = 30;
    c.wall = WallSpec{40};
    c.name = "wall at 40";
    const CaseRun r = check(c);
    EXPECT_GT(maskGained(*r.node, *groundOnly(c)), 200) << "the wall catches shadow the floor did not";
    Case low = c;
    low.wall = WallSpec{30, 0, 25};
    low.name = "wall at 30, 25 high";
    check(low);
    Case turned = c;
    turned.wall = WallSpec{50, 30};
    turned.azimuth = -20;
    turned.name = "wall at 50 turned 30";
    check(turned);
    Case directional = c;
    directional.directional = true;
    directional.name = "wall at 40, directional";
    check(directional);
}

TEST(ShadowExtensions, WallBetweenTheCharacterAndTheLightIsUnlit)
{
    // The light behind the wall: the face the camera sees is not lit, and takes no cast shadow.
    Case c;
    c.azimuth = 180;
    c.elevation = 40;
    c.lightDistance = 400;
    c.wall = WallSpec{20};
    c.name = "light behind the wall";
    const CaseRun r = check(c, mainFigure(), false);
    EXPECT_TRUE(allZero(*r.node)) << "the wall shades the floor in front of it: no light, no cast shadow";
    // A low wall: the light clears it and reaches part of the floor, where the character's shadow
    // shows; the wall's own shadow covers the rest.
    Case low = c;
    low.wall = WallSpec{25, 0, 40};
    low.elevation = 35;
    low.name = "light behind a low wall";
    const CaseRun part = check(low, mainFigure(), false);
    EXPECT_GT(part.agreement.refMask, 30);
    Case open = low;
    open.wall.reset();
    EXPECT_LT(part.agreement.nodeMask, agree(*groundOnly(open), part.ref).nodeMask);
}

TEST(ShadowExtensions, BoxTakesTheShadow)
{
    Case c;
    c.azimuth = 25;
    c.elevation = 35;
    c.box = BoxSpec{10, 45, 90, 30, 35};
    c.name = "box behind the character";
    const CaseRun r = check(c);
    EXPECT_GT(maskGained(*r.node, *groundOnly(c)), 150);
    Case side = c;
    side.box = BoxSpec{50, 10, 40, 40, 25};
    side.azimuth = -60;
    side.name = "box to the right, light left";
    check(side);
    Case high = c;
    high.horizonRow = 10;
    high.D = 250;
    high.name = "box seen from above";
    check(high);
}

TEST(ShadowExtensions, StepTakesTheShadow)
{
    Case c;
    c.azimuth = 10;
    c.elevation = 35;
    c.step = StepSpec{25, 15};
    c.name = "step at 25, 15 high";
    const CaseRun r = check(c);
    EXPECT_GT(maskGained(*r.node, *groundOnly(c)), 50);
    Case high = c;
    high.horizonRow = 20;
    high.D = 300;
    high.step = StepSpec{20, 30};
    high.name = "step seen from above";
    check(high);
}

TEST(ShadowExtensions, GroundOffLeavesOnlyTheOtherReceivers)
{
    Case c;
    c.azimuth = 15;
    c.elevation = 30;
    c.ground = false;
    c.wall = WallSpec{40};
    c.name = "wall without ground";
    const CaseRun r = check(c);
    // Below the wall's foot there is no receiver: nothing in the lowest rows.
    for (int y = 145; y < kH; ++y)
        for (int x = 0; x < kW; ++x) EXPECT_EQ(r.node->at(x, y, 3), 0.0f);
    Case none;
    none.ground = false;
    none.name = "no receiver at all";
    NodeHarness h("ShadowMapProject");
    apply(h, none, mainFigure());
    EXPECT_TRUE(allZero(*h.evaluate()));
}

// ---- Depth-image receiver --------------------------------------------------------------------------

namespace {

// World z, per pixel, of the first surface of a solid (given as a ray caster) seen by the camera of
// `c`: a synthetic background depth in R (and 1 in A).
Image depthImage(const Case& c, const std::function<std::optional<double>(V3 origin, V3 dir, double tmin)>& solid)
{
    Image img(Box2i{0, 0, kW, kH}, Box2i{0, 0, kW, kH});
    const bool ortho = std::isinf(c.D);
    const double cy = kH / 2.0 - c.horizonRow;
    for (int j = 0; j < kH; ++j)
        for (int i = 0; i < kW; ++i) {
            const double u = i + 0.5, v = j + 0.5;
            const V3 P{u - kW / 2.0, kH / 2.0 - v, 0};
            const V3 origin = ortho ? P : V3{0, cy, c.D};
            const V3 dir = ortho ? V3{0, 0, -1} : P - origin;
            float* p = img.pixel(i, j);
            const auto t = solid(origin, dir, ortho ? -INFINITY : 0);
            p[0] = t ? float((origin + *t * dir).z) : INFINITY;
            p[1] = p[2] = 0;
            p[3] = 1;
        }
    return img;
}

// A flight of stairs rising away from the viewer from world y `y0`: treads `run` deep and `rise`
// high, the first riser at z = -z0.
std::optional<double> stairs(V3 o, V3 dir, double tmin, double y0, double z0, double run, double rise, int steps)
{
    std::optional<double> best;
    const auto keep = [&](double t) {
        if (t > tmin && (!best || t < *best)) best = t;
    };
    // The floor in front of the stairs (z > -z0), each tread (y = y0 + k rise over its depth) and
    // each riser (z = -z0 - k run, from y0 + k rise to y0 + (k + 1) rise).
    for (int k = 0; k <= steps; ++k) {
        const double y = y0 + k * rise;
        if (dir.y != 0) {
            const double t = (y - o.y) / dir.y;
            const double z = o.z + t * dir.z;
            const double zFront = k == 0 ? INFINITY : -z0 - (k - 1) * run, zBack = k == steps ? -INFINITY : -z0 - k * run;
            if (z <= zFront && z >= zBack && dir.y < 0) keep(t);
        }
        if (k < steps && dir.z != 0) {
            const double zr = -z0 - k * run;
            const double t = (zr - o.z) / dir.z;
            const double yy = o.y + t * dir.y;
            if (yy >= y && yy <= y + rise && dir.z < 0) keep(t);
        }
    }
    return best;
}

} // namespace

TEST(ShadowExtensions, DepthImageOfTheGroundIsTheGround)
{
    // The depth of the level ground itself, given as an image with the virtual ground off, casts the
    // same shadow as the ground.
    Case c;
    c.name = "depth image of the ground";
    const double yg = kH / 2.0 - (lowestOpaqueRow(mainFigure()) + 1);
    const Image depth = depthImage(c, [&](V3 o, V3 dir, double tmin) -> std::optional<double> {
        if (dir.y >= 0) return std::nullopt;
        const double t = (yg - o.y) / dir.y;
        return t > tmin ? std::optional<double>(t) : std::nullopt;
    });
    Case d = c;
    d.ground = false;
    d.depth = &depth;
    const CaseRun r = check(d);
    NodeHarness plain("ShadowMapProject");
    apply(plain, c, mainFigure());
    EXPECT_GE(kage::testing::maskIoU(*r.node, *plain.evaluate(), 3, 0.5), 0.98);
}

TEST(ShadowExtensions, DepthImageStairs)
{
    // Drawn stairs behind the character: the shadow runs back across the floor and up the steps.
    const double yg = kH / 2.0 - (lowestOpaqueRow(mainFigure()) + 1);
    for (const double horizon : {80.0, 30.0}) {
        Case c;
        c.horizonRow = horizon;
        c.azimuth = 15;
        c.elevation = 30;
        c.ground = false;
        const Image depth = depthImage(c, [&](V3 o, V3 dir, double tmin) { return stairs(o, dir, tmin, yg, 20, 14, 10, 6); });
        c.depth = &depth;
        c.name = "stairs, horizon " + std::to_string(int(horizon));
        const CaseRun r = check(c);
        // Unlike a flat ground: the shadow bends on the risers.
        Case flat = c;
        flat.depth = nullptr;
        flat.ground = true;
        EXPECT_LT(kage::testing::maskIoU(*r.node, *groundOnly(flat), 3, 0.5), 0.9) << c.name;
    }
    Case ortho;
    ortho.D = INFINITY;
    ortho.azimuth = 15;
    ortho.elevation = 30;
    ortho.ground = false;
    const Image depth = depthImage(ortho, [&](V3 o, V3 dir, double tmin) { return stairs(o, dir, tmin, yg, 10, 12, 10, 8); });
    ortho.depth = &depth;
    ortho.name = "stairs, orthographic";
    check(ortho);
}

TEST(ShadowExtensions, ExtraInputsMustHaveTheOccludersFrame)
{
    Image small(Box2i{0, 0, 100, 100}, Box2i{0, 0, 100, 100});
    for (const std::string port : {"receiver_depth", "other", "receiver_matte"}) {
        NodeHarness g("ShadowMapProject");
        g.input("occluder", mainFigure()).input(port, small);
        // The message every node gives for a frame-size mismatch (Context::requireSameFrame).
        EXPECT_EQ(kage::testing::errorMessage([&] { g.evaluate(); }),
                  "node 'subject' at frame 1: input '" + port + "' is 100 x 100 but input 'occluder' is " + std::to_string(kW) + " x " +
                      std::to_string(kH) + ": both inputs must have the same frame size");
    }
}

// ---- Two occluders ----------------------------------------------------------------------------------

namespace {

// The row where the level ground at depth z is seen, for the default camera: a character standing
// there at that depth has its feet on the ground.
double groundRowAt(double z, double D, double horizonRow, double yg)
{
    const double cy = kH / 2.0 - horizonRow;
    return kH / 2.0 - (cy + D * (yg - cy) / (D - z));
}

} // namespace

TEST(ShadowExtensions, TwoOccludersShadowTheGroundAndEachOther)
{
    // The character at z = 0, a second one 60 pixels behind and to the right, standing on the
    // ground; a light from the front left throws the first's shadow back onto the second.
    const Image main = mainFigure();
    const double yg = kH / 2.0 - (lowestOpaqueRow(main) + 1);
    Case c;
    c.azimuth = -35;
    c.elevation = 25;
    c.otherDepth = -60;
    const double feet = groundRowAt(c.otherDepth, c.D, c.horizonRow, yg);
    const Image other = figure(kW, kH, 150, feet, 80);
    c.other = &other;
    c.name = "two occluders, z 0 and -60";
    const CaseRun r = check(c, main);
    // Shadow falls on the second character's opaque pixels.
    long onOther = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) onOther += other.at(x, y, 3) >= 0.5f && main.at(x, y, 3) < 0.5f && r.node->at(x, y, 3) >= 0.5f;
    std::cout << "[ shadow+ ] shadow pixels on the second character: " << onOther << std::endl;
    EXPECT_GT(onOther, 100);
    // The second character's own shadow is there too: more than the first's alone.
    NodeHarness alone("ShadowMapProject");
    Case one = c;
    one.other = nullptr;
    apply(alone, one, main);
    EXPECT_GT(maskGained(*r.node, *alone.evaluate()), 300);

    // The other way round: the light behind on the right puts the second's shadow onto the first.
    Case back = c;
    back.azimuth = 150;
    back.elevation = 30;
    back.name = "two occluders, light behind";
    check(back, main);
    // In front of the character (z = +40) and with a directional light.
    Case front = c;
    front.otherDepth = 40;
    const Image near = figure(kW, kH, 60, groundRowAt(40, c.D, c.horizonRow, yg), 95);
    front.other = &near;
    front.azimuth = 150;
    front.directional = true;
    front.name = "two occluders, z 0 and +40, directional";
    check(front, main);
    // Orthographic: the layers are not scaled; on a ground rising at 45 degrees both are seen.
    Case ortho = c;
    ortho.D = INFINITY;
    ortho.declination = 45;
    ortho.azimuth = -30;
    ortho.elevation = 30;
    const Image beside = figure(kW, kH, 170, 130, 70);
    ortho.other = &beside;
    ortho.otherDepth = -40;
    ortho.name = "two occluders, orthographic";
    check(ortho, main);
    // Both layers inflated: each casts grown, and each still receives where it is drawn.
    Case fat = c;
    fat.inflate = 3;
    fat.name = "two occluders, inflate 3";
    check(fat, main);
}

namespace {

// The world y of the ground line under a character drawn with its feet on image row `row` at
// depth z (its lowest opaque row plus one): the point seen there at that depth.
double groundAt(double row, double z, const Case& c)
{
    const double cy = kH / 2.0 - c.horizonRow, s = std::isinf(c.D) ? 1.0 : (c.D - z) / c.D;
    return cy + s * (kH / 2.0 - row - cy);
}

// Mask pixels of the shadow on layer `k` of `drawn` where it is the nearest opaque layer.
long onLayer(const Image& shadow, const std::vector<std::pair<const Image*, double>>& drawn, size_t k)
{
    long n = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            if (drawn[k].first->at(x, y, 3) < 0.5f || shadow.at(x, y, 3) < 0.5f) continue;
            bool hidden = false;
            for (size_t m = 0; m < drawn.size(); ++m) hidden = hidden || (drawn[m].second > drawn[k].second && drawn[m].first->at(x, y, 3) >= 0.5f);
            n += !hidden;
        }
    return n;
}

} // namespace

TEST(ShadowExtensions, CharacterAtItsOwnDepth)
{
    // The character alone at depth -50, drawn as it is seen there: the ground passes under its
    // feet at that depth and the light's pivot stands there.
    const Image main = mainFigure();
    for (double declination : {90.0, 60.0}) {
        Case c;
        c.azimuth = 25;
        c.elevation = 40;
        c.mainDepth = -50;
        c.declination = declination;
        c.name = "depth -50, declination " + num(declination);
        const CaseRun r = check(c, main);
        // Not the layer-plane cast: the same drawing at depth 0 shadows elsewhere.
        Case flat = c;
        flat.mainDepth = 0;
        EXPECT_LT(kage::testing::maskIoU(*r.node, *groundOnly(flat, main), 3, 0.5), 0.95) << c.name;
    }
    Case near;
    near.azimuth = -30;
    near.elevation = 35;
    near.mainDepth = 40;
    near.directional = true;
    near.name = "depth +40, directional";
    check(near, main);
    Case ortho;
    ortho.D = INFINITY;
    ortho.declination = 45;
    ortho.mainDepth = -30;
    ortho.name = "depth -30, orthographic, declination 45";
    check(ortho, main);
}

TEST(ShadowExtensions, ThreeOccludersAtThreeDepths)
{
    // Three characters, none in the layer plane: the nearest at z = +30 on the left, the character
    // itself at -20 in the middle, the farthest at -90 on the right, each standing on the ground.
    // Lit from the front left each casts back onto the next; lit from behind on the right the other
    // way round. Every one casts on the ground too.
    const Image main = mainFigure();
    Case c;
    c.mainDepth = -20;
    const double yg = groundAt(lowestOpaqueRow(main) + 1, c.mainDepth, c);
    const Image near = figure(kW, kH, 62, groundRowAt(30, c.D, c.horizonRow, yg), 95);
    const Image far = figure(kW, kH, 168, groundRowAt(-90, c.D, c.horizonRow, yg), 80);
    c.other = &near;
    c.otherDepth = 30;
    c.more = {{&far, -90}};
    const std::vector<std::pair<const Image*, double>> drawn{{&main, -20}, {&near, 30}, {&far, -90}};
    long received[3] = {0, 0, 0};
    for (const auto& [azimuth, elevation] : std::vector<std::pair<double, double>>{{-35, 25}, {150, 30}}) {
        Case lit = c;
        lit.azimuth = azimuth;
        lit.elevation = elevation;
        lit.name = "three occluders, azimuth " + num(azimuth);
        const CaseRun r = check(lit, main);
        for (size_t k = 0; k < 3; ++k) {
            const long n = onLayer(*r.node, drawn, k);
            std::printf("[ shadow+ ]   on the layer at z %g: %ld shadow pixels\n", drawn[k].second, n);
            received[k] += n;
        }
        // Each layer adds its own shadow: taking any one away loses mask pixels somewhere.
        for (size_t k = 1; k < 3; ++k) {
            Case fewer = lit;
            fewer.more.clear();
            if (k == 1) {  // without the nearest: the farthest takes its port
                fewer.other = &far;
                fewer.otherDepth = -90;
            }
            NodeHarness h("ShadowMapProject");
            apply(h, fewer, main);
            EXPECT_GT(maskGained(*r.node, *h.evaluate()), 50) << lit.name << ", layer " << k;
        }
    }
    for (size_t k = 0; k < 3; ++k) EXPECT_GT(received[k], 100) << "the layer at z " << drawn[k].second << " receives shadow";
    // A fourth layer at -40 on the far right, with a directional light.
    const Image mid = figure(kW, kH, 205, groundRowAt(-40, c.D, c.horizonRow, yg), 70);
    Case four = c;
    four.more = {{&far, -90}, {&mid, -40}};
    four.azimuth = -40;
    four.elevation = 30;
    four.directional = true;
    four.name = "four occluders, directional";
    check(four, main);
}

TEST(ShadowExtensions, LayerDepthsBehindTheCameraAreErrors)
{
    for (const auto& [port, param] : std::vector<std::pair<std::string, std::string>>{{"", "depth"}, {"other_2", "other_2_depth"}, {"other_3", "other_3_depth"}}) {
        NodeHarness h("ShadowMapProject");
        h.input("occluder", mainFigure()).set(param, 3 * kH + 10);
        if (!port.empty()) h.input(port, mainFigure());
        const std::string msg = kage::testing::errorMessage([&] { h.evaluate(); });
        EXPECT_NE(msg.find(param), std::string::npos) << msg;
    }
}

TEST(ShadowExtensions, OtherDepthBehindTheCameraIsAnError)
{
    NodeHarness h("ShadowMapProject");
    h.input("occluder", mainFigure()).input("other", mainFigure()).set("other_depth", 3 * kH + 10);
    const std::string msg = kage::testing::errorMessage([&] { h.evaluate(); });
    EXPECT_NE(msg.find("other_depth"), std::string::npos) << msg;
}

// ---- Fade, range and the receiver matte ---------------------------------------------------------------

TEST(ShadowExtensions, FadeAndRange)
{
    Case c;
    c.azimuth = 20;
    c.elevation = 30;
    const CaseRun full = check([&] {
        Case k = c;
        k.name = "no fade";
        return k;
    }());
    Case f = c;
    f.fade = 250;
    f.name = "fade 250";
    const CaseRun faded = check(f);
    Case g = c;
    g.range = 80;
    g.name = "range 80";
    const CaseRun ranged = check(g);
    EXPECT_LT(faded.agreement.refMask, full.agreement.refMask);
    EXPECT_LT(ranged.agreement.refMask, full.agreement.refMask);
    // Near the feet the fade barely thins the shadow; far out it is gone.
    const int row = lowestOpaqueRow(mainFigure());
    EXPECT_GT(faded.node->at(112, row, 3), 0.9f);
}

// ---- Soft shadows ---------------------------------------------------------------------------------------

namespace {

// The pixels of partial coverage (0.1 to 0.9) in the given rows: how soft the edge is there.
long partialPixels(const Image& img, int y0, int y1)
{
    long n = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = 0; x < img.frameWidth(); ++x) {
            const float s = img.at(x, y, 3);
            n += s > 0.1f && s < 0.9f;
        }
    return n;
}

} // namespace

TEST(ShadowExtensions, ContactHardening)
{
    // Sharp at the feet, soft toward the head's end of the shadow: seen from above (horizon row 10)
    // the shadow behind the character is long.
    Case c;
    c.azimuth = 20;
    c.elevation = 35;
    c.horizonRow = 10;
    c.D = 300;
    c.contactSoftness = 0.08;
    c.softSamples = 64;
    c.name = "contact_softness 0.08";
    const CaseRun r = check(c);
    Case hard = c;
    hard.contactSoftness = 0;
    hard.name = "hard, for comparison";
    const CaseRun h = check(hard);
    // The rows the hard shadow spans; its first and last sixths are the tip and the feet.
    int top = kH, bottom = -1;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            if (h.node->at(x, y, 3) >= 0.5f) {
                top = std::min(top, y);
                bottom = std::max(bottom, y);
            }
    ASSERT_GT(bottom - top, 30);
    const int sixth = (bottom - top) / 6;
    const long nearSoft = partialPixels(*r.node, bottom - sixth, bottom + 1), nearHard = partialPixels(*h.node, bottom - sixth, bottom + 1);
    const long farSoft = partialPixels(*r.node, top - sixth, top + sixth), farHard = partialPixels(*h.node, top - sixth, top + sixth);
    std::cout << "[ shadow+ ] partial pixels at the feet: soft " << nearSoft << ", hard " << nearHard << "; at the tip: soft " << farSoft
              << ", hard " << farHard << std::endl;
    EXPECT_GT(farSoft, 2 * farHard) << "soft far from the contact";
    EXPECT_GT(double(farSoft) / double(std::max(1L, farHard)), 1.5 * double(nearSoft) / double(std::max(1L, nearHard))) << "sharper at the feet";
    Case dir = c;
    dir.directional = true;
    dir.name = "contact_softness 0.08, directional";
    check(dir);
    // soft_radius alone is a uniform softening, as soft at the feet as at the tip; with
    // contact_softness it is the blend of the two.
    Case uniform = c;
    uniform.contactSoftness = 0;
    uniform.softRadius = 3;
    uniform.name = "soft_radius 3";
    const CaseRun u = check(uniform);
    const long nearUniform = partialPixels(*u.node, bottom - sixth, bottom + 1);
    EXPECT_GT(nearUniform, nearSoft) << "a uniform softening blurs the contact too";
    Case blend = c;
    blend.softRadius = 1.5;
    blend.name = "soft_radius 1.5 + contact_softness 0.08";
    check(blend);
}

TEST(ShadowExtensions, AreaLight)
{
    Case c;
    c.azimuth = 20;
    c.elevation = 40;
    c.lightRadius = 25;
    c.softSamples = 64;
    c.name = "light_radius 25, 64 samples";
    const CaseRun r = check(c);
    Case hard = c;
    hard.lightRadius = 0;
    hard.name = "point light, for comparison";
    const CaseRun h = check(hard);
    EXPECT_GT(partialPixels(*r.node, 0, kH), 2 * partialPixels(*h.node, 0, kH)) << "an area light softens the edge";
    Case dir = c;
    dir.directional = true;
    dir.name = "light_radius 25, directional";
    check(dir);
    Case wall = c;
    wall.wall = WallSpec{40};
    wall.azimuth = 15;
    wall.elevation = 30;
    wall.name = "light_radius 25 onto a wall";
    check(wall);
}

namespace {

// The per-channel shadow s_c = s - (the light let through), from a coverage and a light image.
Image channelShadow(const Image& coverage, const Image& light, int ch)
{
    Image out(coverage.frame(), coverage.frame());
    for (int y = 0; y < coverage.frameHeight(); ++y)
        for (int x = 0; x < coverage.frameWidth(); ++x) {
            float* p = out.pixel(x, y);
            p[0] = p[1] = p[2] = p[3] = coverage.at(x, y, 3) - light.at(x, y, ch);
        }
    return out;
}

// Runs a transmission case: the coverage as check() does, and each channel's shadow s_c held to
// the caster's at the same thresholds. Returns the node's light output.
ImagePtr checkTransmission(const Case& c, const Image& occ)
{
    const CaseRun r = check(c, occ);
    NodeHarness h("ShadowMapProject");
    apply(h, c, occ);
    const ImagePtr light = h.evaluateOutput("light");
    Reference ref(c, occ);
    const Image cover = ref.render();
    double lightSum = 0;
    long inMask = 0;
    for (int ch = 0; ch < 3; ++ch) {
        const Agreement a = agree(channelShadow(*r.node, *light, ch), channelShadow(cover, ref.light, ch));
        std::printf("[ shadow+ ] %-40s channel %d: IoU %.4f  mean|d| %.4f  mask px node %ld ref %ld\n", c.name.c_str(), ch, a.iou, a.meanAbs, a.nodeMask,
                    a.refMask);
        EXPECT_GE(a.iou, 0.98) << c.name << ", channel " << ch;
        EXPECT_LE(a.meanAbs, 0.02) << c.name << ", channel " << ch;
        EXPECT_GE(a.refMask, 100) << c.name << ", channel " << ch;
    }
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            if (r.node->at(x, y, 3) >= 0.5f) {
                lightSum += light->at(x, y, 0);
                ++inMask;
            }
    std::printf("[ shadow+ ] %-40s mean red light let through in the shadow: %.4f\n", c.name.c_str(), inMask ? lightSum / inMask : 0.0);
    return light;
}

} // namespace

TEST(ShadowExtensions, LightTransmission)
{
    // The figure's colour is (0.8, 0.6, 0.5): with transmission 0.5 it stops 0.6, 0.7 and 0.75 of
    // the light in red, green and blue where it is opaque.
    const Image main = mainFigure();
    Case c;
    c.azimuth = 25;
    c.elevation = 40;
    c.transmission = 0.5;
    c.name = "transmission 0.5";
    const ImagePtr light = checkTransmission(c, main);
    // Deep in the shadow the light let through is the colour's share: red more than blue.
    long warmer = 0, pixels = 0;
    const ImagePtr cover = [&] {
        NodeHarness h("ShadowMapProject");
        apply(h, c, main);
        return h.evaluate();
    }();
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            if (cover->at(x, y, 3) > 0.99f) {
                ++pixels;
                warmer += light->at(x, y, 0) > light->at(x, y, 2) + 0.1f;
                EXPECT_NEAR(light->at(x, y, 0), 0.4f, 0.05f) << x << ", " << y;
            }
    EXPECT_GT(pixels, 100);
    EXPECT_EQ(warmer, pixels);
    // The coverage itself does not change with transmission.
    Case grey = c;
    grey.transmission = 0;
    EXPECT_EQ(maskGained(*cover, *groundOnly(grey, main)), 0);
    EXPECT_EQ(maskGained(*groundOnly(grey, main), *cover), 0);
    // Without transmission the light output is empty.
    NodeHarness none("ShadowMapProject");
    apply(none, grey, main);
    EXPECT_TRUE(none.evaluateOutput("light")->dataWindow().empty());

    // Two layers, the second a blue glass: each tints what passes it, on the ground and on the
    // other; and with an area light.
    const double yg = kH / 2.0 - (lowestOpaqueRow(main) + 1);
    Image glass = figure(kW, kH, 150, groundRowAt(-60, c.D, c.horizonRow, yg), 80);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            float* p = glass.dataWindow().contains(x, y) ? glass.pixel(x, y) : nullptr;
            if (!p) continue;
            p[0] = 0.1f * p[3];
            p[1] = 0.3f * p[3];
            p[2] = 0.9f * p[3];
        }
    Case two = c;
    two.azimuth = -35;
    two.elevation = 25;
    two.other = &glass;
    two.transmission = 0.4;
    two.name = "transmission 0.4, two layers";
    checkTransmission(two, main);
    Case soft = c;
    soft.lightRadius = 20;
    soft.name = "transmission 0.5, light_radius 20";
    checkTransmission(soft, main);
}

TEST(ShadowExtensions, ShadowGroupGivesTheLightLetThrough)
{
    // The group's output light is (opacity t, 0), t the node's light output (blurred as the shadow
    // is; here blur_sigma 0): over a white background under the shadow layer (opacity s, black)
    // it leaves exactly the light that passes, 1 - opacity s_c.
    const Image main = mainFigure();
    kage::testing::TempDir dir("kage_transmission_test");
    WriteOptions exact;
    exact.dataType = "float";
    writeImage(dir.file("main.exr"), {{"", &main}}, exact);
    const std::string text = R"({"kage": 1, "nodes": {
      "character": {"type": "Read", "params": {"file": "main.exr"}},
      "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
                 "params": {"transmission": 0.6, "overhead": "off", "opacity": 0.8}}}})";
    const Graph graph = parseGraph(text, dir.file("shot.kage"), Registry::global());
    const ExecGraph exec = compile(graph, Registry::global());
    Cache cache;
    Evaluator eval(exec, cache);
    const ImagePtr layer = eval.pullImage(*exec.resolve("shadow"), 1, 0);
    const ImagePtr light = eval.pullImage(*exec.resolve("shadow", "light"), 1, 0);
    NodeHarness project("ShadowMapProject");
    // The drawing as Read gives it (its data window may differ, and the map's texels with it).
    const Image read = readImage(dir.file("main.exr"));
    project.input("occluder", read).input("source", read).set("transmission", 0.6).set("overhead", "off");
    const ImagePtr s = project.evaluate();
    const ImagePtr t = project.evaluateOutput("light");
    long checked = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            if (s->at(x, y, 3) < 0.5f) continue;
            ++checked;
            EXPECT_NEAR(layer->at(x, y, 3), 0.8f * s->at(x, y, 3), 1e-6f);
            EXPECT_EQ(light->at(x, y, 3), 0.0f);
            for (int ch = 0; ch < 3; ++ch) {
                EXPECT_NEAR(light->at(x, y, ch), 0.8f * t->at(x, y, ch), 1e-6f) << x << ", " << y;
                // White, then the shadow over it, then the light over that.
                const float white = 1 - layer->at(x, y, 3) + layer->at(x, y, ch) + light->at(x, y, ch);
                EXPECT_NEAR(white, 1 - 0.8f * (s->at(x, y, 3) - t->at(x, y, ch)), 1e-5f);
            }
        }
    EXPECT_GT(checked, 100);
}

TEST(ShadowExtensions, OverheadAreaLights)
{
    // The paper's overhead case with each virtual light a disc: the light nearly in the layer
    // plane (elevation 82, so within the 10 degree threshold), N virtual lights about it, each
    // light_radius 12 and sampled; held to the caster at the model's overhead mask level 1 / (2N)
    // (below every non-zero value of the mean over points; the discs' mean is continuous). A tall
    // figure, so that the blob under it is large enough to measure.
    const Image tall = figure(kW, kH, 115, 150, 140);
    for (int n : {4, 6}) {
        Case c;
        c.azimuth = 30;
        c.elevation = 82;
        c.overheadLights = n;
        c.lightRadius = 12;
        c.softSamples = n == 4 ? 128 : 80;  // within the node's budget of map texels
        c.mapResolution = 1024;
        c.name = "overhead " + std::to_string(n) + " discs of radius 12";
        const CaseRun r = check(c, tall);
        // The discs soften the blob: more partial pixels than the same virtual lights as points.
        Case points = c;
        points.lightRadius = 0;
        points.name = "overhead " + std::to_string(n) + " points";
        const CaseRun p = check(points, tall);
        EXPECT_GT(partialPixels(*r.node, 0, kH), partialPixels(*p.node, 0, kH) * 11 / 10) << c.name;
    }
    Case dir;
    dir.azimuth = -20;
    dir.elevation = 83;
    dir.directional = true;
    dir.overheadLights = 4;
    dir.lightRadius = 12;
    dir.softSamples = 128;
    dir.mapResolution = 1024;
    dir.name = "overhead 4 discs, directional";
    check(dir, tall);
}

// ---- The casting shape ------------------------------------------------------------------------------

TEST(ShadowExtensions, InflateAndDeflate)
{
    Case c;
    c.azimuth = 25;
    c.elevation = 40;
    c.name = "as drawn";
    const CaseRun plain = check(c);
    Case fat = c;
    fat.inflate = 4;
    fat.name = "inflate 4";
    const CaseRun grown = check(fat);
    Case thin = c;
    thin.inflate = -3;
    thin.name = "inflate -3 (deflate)";
    const CaseRun shrunk = check(thin);
    EXPECT_GT(grown.agreement.refMask, plain.agreement.refMask * 11 / 10);
    EXPECT_LT(shrunk.agreement.refMask, plain.agreement.refMask * 9 / 10);
    // Inflating then casting covers the plain shadow.
    EXPECT_EQ(maskGained(*plain.node, *grown.node), 0);
}

TEST(ShadowExtensions, EllipseShape)
{
    // The stylised blob: the ellipse of the character's moments, cast by the same light on the same
    // ground.
    Case c;
    c.azimuth = 25;
    c.elevation = 40;
    c.ellipse = true;
    c.name = "shape ellipse";
    const CaseRun r = check(c);
    Case plain = c;
    plain.ellipse = false;
    EXPECT_LT(kage::testing::maskIoU(*r.node, *groundOnly(plain), 3, 0.5), 0.9) << "not the silhouette's shadow";
    Case inflatedEllipse = c;
    inflatedEllipse.inflate = 3;
    inflatedEllipse.name = "shape ellipse, inflate 3";
    check(inflatedEllipse);
}

namespace {

// The top and bottom rows of a mask s >= 0.5 (-1 when empty).
std::pair<int, int> maskRows(const Image& img)
{
    int top = -1, bottom = -1;
    for (int y = 0; y < img.frameHeight(); ++y)
        for (int x = 0; x < img.frameWidth(); ++x)
            if (img.at(x, y, 3) >= 0.5f) {
                if (top < 0) top = y;
                bottom = y;
            }
    return {top, bottom};
}

} // namespace

TEST(ShadowExtensions, ContactEllipseShape)
{
    // The blob fitted to the contact: the ellipse of the rows near the feet only, cast by the same
    // light. It is smaller than the whole silhouette's ellipse and starts at the feet.
    const Image main = mainFigure();
    Case c;
    c.azimuth = 25;
    c.elevation = 22;
    c.contact = true;
    c.name = "shape contact (auto height)";
    const CaseRun r = check(c);
    Case whole = c;
    whole.contact = false;
    whole.ellipse = true;
    const ImagePtr w = groundOnly(whole);
    const long contactMask = r.agreement.nodeMask;
    long wholeMask = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) wholeMask += w->at(x, y, 3) >= 0.5f;
    std::printf("[ shadow+ ] mask px: contact ellipse %ld, whole ellipse %ld\n", contactMask, wholeMask);
    EXPECT_LT(contactMask, wholeMask / 2);
    // The blob touches the ground line under the feet: its shadow's nearest row is at the feet.
    const int feet = lowestOpaqueRow(main) + 1;
    const auto [top, bottom] = maskRows(*r.node);
    EXPECT_GE(bottom, feet - 4) << "the blob's shadow starts at the feet";
    EXPECT_LT(maskRows(*w).first, top) << "the whole ellipse's shadow reaches further";
    // An explicit height, a point light behind, and a directional light on a ground at 60 degrees.
    Case band = c;
    band.contactHeight = 30;
    band.azimuth = 150;
    band.elevation = 35;
    band.name = "shape contact, contact_height 30";
    check(band);
    Case tilted = c;
    tilted.contactHeight = 16;
    tilted.directional = true;
    tilted.declination = 60;
    tilted.name = "shape contact 16, directional, 60 degrees";
    check(tilted);
    // The height changes the blob.
    EXPECT_LT(kage::testing::maskIoU(*r.node, *groundOnly(band), 3, 0.5), 0.9);
}

TEST(ShadowExtensions, ContactHeightMustBePositive)
{
    NodeHarness h("ShadowMapProject");
    const std::string msg = kage::testing::errorMessage([&] { h.set("contact_height", 0); });
    EXPECT_NE(msg.find("contact_height"), std::string::npos) << msg;
}

TEST(ShadowExtensions, ReceiverMatteClipsTheShadow)
{
    Image matte(Box2i{0, 0, kW, kH}, Box2i{0, 0, 110, kH});
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < 110; ++x)
            for (int ch = 0; ch < 4; ++ch) matte.pixel(x, y)[ch] = 1;
    Case c;
    c.azimuth = -10;
    c.matte = &matte;
    c.name = "matte: left part of the floor";
    const CaseRun r = check(c, mainFigure(), false);
    EXPECT_GT(r.agreement.refMask, 40);
    for (int y = 0; y < kH; ++y)
        for (int x = 110; x < kW; ++x) ASSERT_EQ(r.node->at(x, y, 3), 0.0f) << x << "," << y;
}

// ---- Edge cases -------------------------------------------------------------------------------------

TEST(ShadowExtensions, CharacterTouchingTheBorder)
{
    // The figure cut by the left edge: texels beyond the frame are 0, and the cast agrees.
    const Image cut = figure(kW, kH, 8, 140, 90);
    Case c;
    c.azimuth = -40;
    c.name = "character cut by the border";
    check(c, cut);
    const Image top = figure(kW, kH, 110, 80, 90);  // the head above the top edge
    Case t;
    t.horizonRow = 20;
    t.name = "character cut by the top";
    check(t, top);
}

TEST(ShadowExtensions, GroundRowOutsideTheFrame)
{
    // A ground line 40 rows below the frame: the character floats, its shadow starts outside the
    // frame and runs up into it. Above the frame (and the horizon) the camera sees the ground's
    // underside: nothing.
    Case below;
    below.groundRow = 200;
    below.azimuth = 20;
    below.elevation = 35;
    below.name = "ground_row 200 (below the frame)";
    check(below);
    Case above;
    above.groundRow = -20;
    above.name = "ground_row -20 (above the frame)";
    const CaseRun a = check(above, mainFigure(), false);
    EXPECT_TRUE(allZero(*a.node));
}

TEST(ShadowExtensions, DeclinationAtTheEndsOfItsRange)
{
    for (const double decl : {0.01, 179.99}) {
        NodeHarness h("ShadowMapProject");
        h.input("occluder", mainFigure()).set("declination", decl);
        ImagePtr out;
        ASSERT_NO_THROW(out = h.evaluate()) << decl;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const float s = out->at(x, y, 3);
                ASSERT_TRUE(s >= 0 && s <= 1) << decl;
            }
    }
    // 179.99 falls away: the default camera sees its underside, nothing.
    NodeHarness away("ShadowMapProject");
    away.input("occluder", mainFigure()).set("declination", 179.99);
    EXPECT_TRUE(allZero(*away.evaluate()));
    // 0.01 is nearly the layer plane itself: a receiver point lies within a hundredth of a pixel of
    // the occluder point that shades it, below what the map's float depths and any usable bias
    // resolve. The reference's shadow there lies right under the character (hidden by it in the
    // composite); the node must draw nothing that the reference does not.
    {
        Case c;
        c.declination = 0.01;
        c.azimuth = 20;
        c.elevation = 20;
        NodeHarness h("ShadowMapProject");
        apply(h, c, mainFigure());
        const Image ref = Reference(c, mainFigure()).render();
        EXPECT_EQ(maskGained(*h.evaluate(), ref), 0);
    }
    // A little further from the end (2 degrees, bias 0.01) the map resolves it and agrees.
    Case steep;
    steep.declination = 2;
    steep.azimuth = 20;
    steep.elevation = 20;
    steep.bias = 0.01;
    steep.name = "declination 2, bias 0.01";
    check(steep);
}

TEST(ShadowExtensions, TooManyLightSamplesIsAnErrorNamingThem)
{
    // 64 virtual lights, each a disc of 1024 samples, each with its own map: refused before any is made.
    NodeHarness h("ShadowMapProject");
    h.input("occluder", mainFigure()).set("light_elevation", 89).set("overhead_lights", 64).set("light_radius", 10).set("soft_samples", 1024);
    const std::string msg = kage::testing::errorMessage([&] { h.evaluate(); });
    EXPECT_NE(msg.find("soft_samples"), std::string::npos) << msg;
}

TEST(ShadowExtensions, BadParametersAreNamed)
{
    for (const auto& [param, value] : std::vector<std::pair<std::string, std::string>>{
             {"box_size", "[-1, 10, 10]"}, {"step_height", "-3"}, {"wall_height", "-1"}, {"fade", "0"}, {"depth_channel", "z"}}) {
        NodeHarness h("ShadowMapProject");
        const std::string msg = kage::testing::errorMessage([&] { h.set(param, value); });
        EXPECT_NE(msg.find(param), std::string::npos) << param << ": " << msg;
    }
}

TEST(ShadowExtensions, LightBelowTheGroundWithReceivers)
{
    // A light under the ground: the ground itself stands between it and every receiver above it, so
    // no face the camera sees is lit and nothing casts.
    for (const double el : {-20.0, -5.0}) {
        Case c;
        c.elevation = el;
        c.wall = WallSpec{40};
        c.box = BoxSpec{40, 20, 50, 20, 30};
        c.name = "light below the ground, wall and box, el " + std::to_string(int(el));
        const CaseRun r = check(c, mainFigure(), false);
        EXPECT_TRUE(allZero(*r.node)) << c.name;
    }
}

TEST(ShadowExtensions, LightInTheLayerPlaneWithOverheadOffCastsNothing)
{
    // The light at azimuth 90 lies in the character's plane: no segment from a receiver to it
    // crosses that plane strictly between, so the character casts nothing, on the ground or on the
    // wall. A second layer at z = -20, off the light's plane, still casts onto the wall behind it.
    Case c;
    c.azimuth = 90;
    c.elevation = 30;
    c.wall = WallSpec{25};
    c.otherDepth = -20;
    const double yg = kH / 2.0 - (lowestOpaqueRow(mainFigure()) + 1);
    const Image other = figure(kW, kH, 200, groundRowAt(-20, c.D, c.horizonRow, yg), 70);
    c.other = &other;
    c.name = "light in the layer plane, overhead off";
    const CaseRun r = check(c, mainFigure(), false);
    EXPECT_GT(r.agreement.refMask, 50) << "the second layer casts";
    // The character casts nothing: the same with its layer empty (its raw alpha still fixing the
    // ground and the pivot), away from its own pixels (which receive only while it is there).
    NodeHarness h("ShadowMapProject");
    apply(h, c, mainFigure());
    h.input("occluder", Image(Box2i{0, 0, kW, kH}, Box2i{})).input("source", mainFigure());
    const ImagePtr without = h.evaluate();
    const Image main = mainFigure();
    double worst = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            if (main.at(x, y, 3) < 0.5f) worst = std::max(worst, double(std::abs(r.node->at(x, y, 3) - without->at(x, y, 3))));
    EXPECT_LT(worst, 1e-6);
}

TEST(ShadowExtensions, EmptyFramesInTheGeneralPath)
{
    const Image empty(Box2i{0, 0, kW, kH}, Box2i{});
    // Nothing in either layer: nothing cast, no error (the raw source still fixes the ground).
    {
        NodeHarness h("ShadowMapProject");
        h.input("occluder", empty).input("source", mainFigure()).input("other", empty).set("wall", "true");
        ImagePtr out;
        ASSERT_NO_THROW(out = h.evaluate());
        EXPECT_TRUE(allZero(*out));
    }
    // The character's layer empty in this frame, the other present: the other still casts.
    {
        NodeHarness h("ShadowMapProject");
        const Image other = figure(kW, kH, 150, 130, 70);
        h.input("occluder", empty).input("source", mainFigure()).input("other", other);
        ImagePtr out;
        ASSERT_NO_THROW(out = h.evaluate());
        EXPECT_FALSE(allZero(*out));
    }
}
