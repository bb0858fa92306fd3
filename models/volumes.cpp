#include "models/volumes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

namespace homotex::models {

namespace {
Volume grid(int n, const std::function<double(const Vec3&)>& f)
{
    Volume v;
    v.nx = v.ny = v.nz = n;
    v.units = "mm";
    v.data.resize(v.size());
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) v.data[v.index(i, j, k)] = float(f(v.position(i, j, k)));
    return v;
}

double torus_sdf(const Vec3& p, const Vec3& c, double R, double r)
{
    const Vec3 d = p - c;
    const double rho = std::hypot(d.x(), d.y());
    return r - std::hypot(rho - R, d.z());
}

std::string fmt(const char* what, double a, double b = NAN)
{
    std::ostringstream s;
    s << what << a;
    if (!std::isnan(b)) s << ", " << b;
    return s.str();
}
}  // namespace

VolumeModel ball(int n)
{
    const double L = n - 1, R = 0.3 * L;
    const Vec3 c = Vec3::Constant(L / 2);
    VolumeModel m;
    m.volume = grid(n, [&](const Vec3& p) { return R - (p - c).norm(); });
    m.iso = 0;
    m.description = fmt("sphere (signed distance, positive inside), centre at the grid centre, radius mm ", R);
    return m;
}

VolumeModel torus(int n)
{
    const double L = n - 1, R = 0.25 * L, r = 0.1 * L;
    const Vec3 c = Vec3::Constant(L / 2);
    VolumeModel m;
    m.volume = grid(n, [&](const Vec3& p) { return torus_sdf(p, c, R, r); });
    m.iso = 0;
    m.description = fmt("torus about z (signed distance), major and minor radius mm ", R, r);
    return m;
}

VolumeModel genus2(int n)
{
    const double L = n - 1, R = 0.17 * L, r = 0.065 * L, half = R + r / 2;
    const Vec3 c = Vec3::Constant(L / 2), dx(half, 0, 0);
    VolumeModel m;
    m.volume = grid(n, [&](const Vec3& p) { return std::max(torus_sdf(p, c - dx, R, r), torus_sdf(p, c + dx, R, r)); });
    m.iso = 0;
    m.description = fmt("two tori about z joined side by side (genus 2), major and minor radius mm ", R, r);
    return m;
}

VolumeModel dipole(int n)
{
    const double L = n - 1, a = 0.15 * L, q = a;
    const Vec3 c = Vec3::Constant(L / 2), az(0, 0, a);
    VolumeModel m;
    m.volume = grid(n, [&](const Vec3& p) {
        const double rp = std::max((p - (c + az)).norm(), 1e-9), rm = std::max((p - (c - az)).norm(), 1e-9);
        return std::clamp(q / rp - q / rm, -10.0, 10.0);
    });
    m.iso = 0.5;
    m.description = fmt("potential of a dipole along z (charges +-q at +-a from the centre), a mm ", a);
    return m;
}

VolumeModel noise(int n, std::uint64_t seed)
{
    SplitMix64 rng(seed);
    Volume v;
    v.nx = v.ny = v.nz = n;
    v.units = "mm";
    v.data.resize(v.size());
    for (float& x : v.data) x = float(rng.next() % 256);
    VolumeModel m;
    m.volume = std::move(v);
    m.iso = 127;
    m.description = fmt("white noise, integers 0..255, seed ", double(seed));
    return m;
}

const std::vector<std::string>& volume_model_names()
{
    static const std::vector<std::string> names = {"ball", "torus", "genus2", "dipole", "noise"};
    return names;
}

bool make_volume_model(const std::string& name, int n, std::uint64_t seed, VolumeModel& out)
{
    if (name == "ball") out = ball(n);
    else if (name == "torus") out = torus(n);
    else if (name == "genus2") out = genus2(n);
    else if (name == "dipole") out = dipole(n);
    else if (name == "noise") out = noise(n, seed);
    else return false;
    return true;
}

}  // namespace homotex::models
