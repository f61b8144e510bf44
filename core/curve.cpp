#include "core/curve.h"

#include <algorithm>

namespace kage {

const char* interpName(Interp i)
{
    switch (i) {
    case Interp::Constant: return "constant";
    case Interp::Linear: return "linear";
    case Interp::Smooth: return "smooth";
    case Interp::Spline: return "spline";
    }
    return "linear";
}

bool parseInterp(std::string_view s, Interp& out)
{
    for (Interp i : {Interp::Constant, Interp::Linear, Interp::Smooth, Interp::Spline})
        if (s == interpName(i)) {
            out = i;
            return true;
        }
    return false;
}

namespace {

// Catmull-Rom tangent at key i: from its neighbours whatever their own interpolation, one-sided
// at the ends.
double tangent(const std::vector<Key>& k, size_t i)
{
    const size_t n = k.size();
    const size_t a = i == 0 ? 0 : i - 1;
    const size_t b = i + 1 == n ? i : i + 1;
    return (k[b].value - k[a].value) / (k[b].frame - k[a].frame);
}

} // namespace

double evaluateCurve(const std::vector<Key>& keys, double frame)
{
    if (keys.empty()) return 0;
    if (frame <= keys.front().frame) return keys.front().value;
    if (frame >= keys.back().frame) return keys.back().value;
    const auto next = std::upper_bound(keys.begin(), keys.end(), frame,
                                       [](double f, const Key& k) { return f < k.frame; });
    const size_t i = size_t(next - keys.begin()) - 1;
    const Key& k0 = keys[i];
    const Key& k1 = keys[i + 1];
    const double h = k1.frame - k0.frame;
    const double s = (frame - k0.frame) / h;
    switch (k0.interp) {
    case Interp::Constant: return k0.value;
    case Interp::Linear: return k0.value + (k1.value - k0.value) * s;
    case Interp::Smooth: return k0.value + (k1.value - k0.value) * (s * s * (3 - 2 * s));
    case Interp::Spline: {
        const double s2 = s * s, s3 = s2 * s;
        const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
        const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
        return h00 * k0.value + h10 * h * tangent(keys, i) + h01 * k1.value +
               h11 * h * tangent(keys, i + 1);
    }
    }
    return k0.value;
}

} // namespace kage
