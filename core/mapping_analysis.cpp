// docs/mapping.md §7.
#include "core/mapping_analysis.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace homotex {

double slope_across_turns(double fwd, double back, double central)
{
    const bool agree = fwd * back > 0 && std::abs(fwd - back) <= 0.1 * std::max(std::abs(fwd), std::abs(back));
    if (agree || (fwd == 0 && back == 0)) return central;
    return std::abs(fwd) >= std::abs(back) ? fwd : back;
}

std::optional<ScaleSample> measure_scale(const FrameAt& frame_at, const SurfaceFrame& fr, const MappingParams& p, double step)
{
    Eigen::Matrix2d J;
    const Vec3 T[2] = {fr.T1.normalized(), (fr.T2 - fr.T2.dot(fr.T1.normalized()) * fr.T1.normalized()).normalized()};
    const Vec2 u0 = map_frame(fr, p).uv;
    for (int k = 0; k < 2; ++k) {
        const std::optional<SurfaceFrame> fp = frame_at(fr.P + step * T[k]);
        const std::optional<SurfaceFrame> fm = frame_at(fr.P - step * T[k]);
        if (!fp || !fm) return std::nullopt;
        const Vec2 up = map_frame(*fp, p).uv, um = map_frame(*fm, p).uv;
        // Arc lengths between the projected points, not the nominal steps.
        const double dp = (fp->P - fr.P).norm(), dm = (fr.P - fm->P).norm(), ds = (fp->P - fm->P).norm();
        if (!(dp > 0 && dm > 0 && ds > 0)) return std::nullopt;
        for (int c = 0; c < 2; ++c) J(c, k) = slope_across_turns((up[c] - u0[c]) / dp, (u0[c] - um[c]) / dm, (up[c] - um[c]) / ds);
    }
    const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(J).singularValues();
    ScaleSample s;
    s.area = std::sqrt(sv[0] * sv[1]) / p.density;
    s.anisotropy = sv[1] > 0 ? sv[0] / sv[1] : std::numeric_limits<double>::infinity();
    return s;
}

double percentile(std::vector<double>& v, double p)
{
    if (v.empty()) return 0;
    const double x = p / 100.0 * double(v.size() - 1);
    const std::size_t i = std::size_t(std::floor(x));
    const std::size_t j = std::min(i + 1, v.size() - 1);
    // By selection, not a sort: the i-th order statistic, then the smallest of those above it.
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(i), v.end());
    const double a = v[i];
    const double b = j == i ? a : *std::min_element(v.begin() + std::ptrdiff_t(j), v.end());
    return a + (x - double(i)) * (b - a);
}

ScaleStats summarize(const std::vector<ScaleSample>& s)
{
    ScaleStats r;
    r.count = int(s.size());
    std::vector<double> area, an;
    for (const ScaleSample& x : s) area.push_back(x.area), an.push_back(x.anisotropy);
    r.area_p5 = percentile(area, 5);
    r.area_median = percentile(area, 50);
    r.area_p95 = percentile(area, 95);
    r.aniso_median = percentile(an, 50);
    r.aniso_p95 = percentile(an, 95);
    return r;
}

std::vector<Vec3> fibonacci_sphere(int n)
{
    std::vector<Vec3> pts;
    pts.reserve(std::size_t(n));
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / n;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = golden * i;
        pts.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
    return pts;
}

}   // namespace homotex
