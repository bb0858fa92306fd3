#include "models/volumes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include <oneapi/tbb/parallel_for.h>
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
}   // namespace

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

namespace {
// Hounsfield units of the CT head's tissues.
constexpr float hu_air = -1000, hu_soft = 40, hu_brain = 35, hu_csf = 8, hu_diploe = 500, hu_cortical = 1200, hu_vertebra = 700;

// (p - c) / r's squared norm: below 1 inside the ellipsoid.
double ellipsoid(const Vec3& u, const Vec3& c, const Vec3& r) { return (u - c).cwiseQuotient(r).squaredNorm(); }

// The CT head's tissue at u (grid coordinates over n - 1, centred): its value in HU.
float ct_tissue(const Vec3& u)
{
    const Vec3 head_c(0, 0, 0.08), head_r(0.34, 0.40, 0.36);
    auto inset = [&](double d) { return ellipsoid(u, head_c, head_r - Vec3::Constant(d)); };
    const double rho_neck = std::hypot(u.x(), u.y() - 0.03);
    const double rho_canal = std::hypot(u.x(), u.y() - 0.09);
    const bool in_canal = rho_canal < 0.022 && u.z() < 0.0;
    // The nasal cavity and the nostril that opens it to the outside air.
    const bool nasal = ellipsoid(u, Vec3(0, -0.27, -0.06), Vec3(0.04, 0.07, 0.05)) < 1 || (std::hypot(u.x(), u.z() + 0.09) < 0.016 && u.y() < -0.27);
    if (nasal) return hu_air;
    if (in_canal) return hu_csf;
    if (inset(0.075) < 1) {   // inside the skull: CSF, then the brain with two ventricles
        if (inset(0.083) >= 1) return hu_csf;
        if (ellipsoid(u, Vec3(0.045, 0.0, 0.1), Vec3(0.02, 0.09, 0.035)) < 1 || ellipsoid(u, Vec3(-0.045, 0.0, 0.1), Vec3(0.02, 0.09, 0.035)) < 1)
            return hu_csf;
        return hu_brain;
    }
    if (inset(0.035) < 1) {   // the skull: outer and inner tables around the diploe, a frontal sinus
        if (ellipsoid(u, Vec3(0, -0.325, 0.2), Vec3(0.03, 0.012, 0.02)) < 1) return -950;
        return inset(0.048) < 1 && inset(0.062) >= 1 ? hu_diploe : hu_cortical;
    }
    if (u.z() < -0.12 && rho_canal < 0.06) return hu_vertebra;
    if (inset(0) < 1 || (rho_neck < 0.16 && u.z() < 0.0)) return hu_soft;
    return hu_air;
}
}   // namespace

VolumeModel ct_head(int n, std::uint64_t seed)
{
    const double L = n - 1;
    Volume v;
    v.nx = v.ny = v.nz = n;
    v.units = "mm";
    v.data.resize(v.size());
    tbb::parallel_for(0, n, [&](int k) {
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                // Partial volume: the mean over 3 x 3 x 3 points of the voxel; noise: Gaussian, 12 HU.
                double sum = 0;
                for (int c = 0; c < 27; ++c) {
                    const Vec3 q(i + (c % 3 - 1) / 3.0, j + (c / 3 % 3 - 1) / 3.0, k + (c / 9 - 1) / 3.0);
                    sum += ct_tissue(q / L - Vec3::Constant(0.5));
                }
                SplitMix64 rng(seed ^ (0x9e3779b97f4a7c15ULL * std::uint64_t(v.index(i, j, k) + 1)));
                const double g = std::sqrt(-2 * std::log(1 - rng.uniform())) * std::cos(2 * std::numbers::pi * rng.uniform());
                v.data[v.index(i, j, k)] = float(std::round(sum / 27 + 12 * g));
            }
    });
    VolumeModel m;
    m.volume = std::move(v);
    m.iso = -500;
    m.description = fmt("CT-like head in HU (air -1000, soft tissue 40, skull 1200 around a 500 diploe, brain 35, CSF 8; a nostril, a spinal canal "
                        "through the grid's bottom into the skull), skin iso -500, bone iso 300; side mm ",
                        L);
    return m;
}

VolumeModel dose(int n)
{
    // 198 x 158 x 40 mm, centred on the origin: 2 mm samples at n = 100.
    const double sp = 198.0 / (n - 1);
    Volume v;
    v.nx = n;
    v.ny = int(std::lround(158 / sp)) + 1;
    v.nz = std::max(2, int(std::lround(40 / sp)) + 1);
    v.spacing = Vec3::Constant(sp);
    v.origin = -0.5 * Vec3(v.nx - 1, v.ny - 1, v.nz - 1) * sp;
    v.units = "mm";
    v.data.resize(v.size());
    tbb::parallel_for(0, v.nz, [&](int k) {
        for (int j = 0; j < v.ny; ++j)
            for (int i = 0; i < v.nx; ++i) {
                const Vec3 p = v.position(i, j, k);
                const Vec3 q = p - Vec3(30, -10, 5);
                const double d = 60 * std::exp(-(p.x() * p.x() / (2 * 40.0 * 40) + p.y() * p.y() / (2 * 28.0 * 28) + p.z() * p.z() / (2 * 25.0 * 25))) +
                    15 * std::exp(-q.squaredNorm() / (2 * 12.0 * 12));
                v.data[v.index(i, j, k)] = float(d);
            }
    });
    VolumeModel m;
    m.volume = std::move(v);
    m.iso = 30;
    m.description = "dose-like cloud in Gy (a 60 Gy Gaussian, sigma 40 x 28 x 25 mm, and a 15 Gy boost), 198 x 158 x 40 mm cropped through its 30 Gy "
                    "surface at z = +-20 mm";
    return m;
}

const std::vector<std::string>& volume_model_names()
{
    static const std::vector<std::string> names = {"ball", "torus", "genus2", "dipole", "noise", "ct-head", "dose"};
    return names;
}

int default_size(const std::string& name)
{
    return name == "noise" ? default_noise_size : name == "ct-head" ? default_ct_head_size : name == "dose" ? default_dose_size : default_shape_size;
}

bool make_volume_model(const std::string& name, int n, std::uint64_t seed, VolumeModel& out)
{
    if (name == "ball")
        out = ball(n);
    else if (name == "torus")
        out = torus(n);
    else if (name == "genus2")
        out = genus2(n);
    else if (name == "dipole")
        out = dipole(n);
    else if (name == "noise")
        out = noise(n, seed);
    else if (name == "ct-head")
        out = ct_head(n, seed);
    else if (name == "dose")
        out = dose(n);
    else
        return false;
    return true;
}

}   // namespace homotex::models
