// MATH.md §1; paper §4.1 (the C2 member of the Mitchell-Netravali BC family, B=1, C=0).
#include "core/bspline.h"

#include <algorithm>
#include <cmath>

#include <oneapi/tbb/parallel_for.h>

namespace homotex {

namespace {
// The weights up to derivative order Order (the rest left unset): what evaluate<Order> reads.
template <int Order>
inline BSplineWeights weights(double t)
{
    const double t2 = t * t, t3 = t2 * t, s = 1.0 - t;
    BSplineWeights b;
    b.w[0] = s * s * s / 6.0;
    b.w[1] = (3 * t3 - 6 * t2 + 4) / 6.0;
    b.w[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6.0;
    b.w[3] = t3 / 6.0;
    if constexpr (Order >= 1) {
        b.d[0] = -s * s / 2.0;
        b.d[1] = (3 * t2 - 4 * t) / 2.0;
        b.d[2] = (-3 * t2 + 2 * t + 1) / 2.0;
        b.d[3] = t2 / 2.0;
    }
    if constexpr (Order >= 2) {
        b.dd[0] = s;
        b.dd[1] = 3 * t - 2;
        b.dd[2] = 1 - 3 * t;
        b.dd[3] = t;
    }
    return b;
}
}  // namespace

BSplineWeights bspline_weights(double t) { return weights<2>(t); }

Field::Field(const Volume& v) : v_(v), inv_spacing_(v.spacing.cwiseInverse()) {}


// The separable evaluation shared by sample(), value_gradient() and value(): reduce the 16 rows of
// the neighbourhood along x, the results along y, then z, carrying the derivatives up to Order
// (0: value, 1: and gradient, 2: and Hessian). Fewer orders skip their multiply-adds entirely.
// Inside the grid (every one of the 4 x 4 x 4 samples unclamped, nearly every call) the rows are
// read straight from memory; the arithmetic is the same either way, and so are the results.
template <int Order>
FieldSample Field::evaluate(const Vec3& x) const
{
    const Vec3 u = (x - v_.origin).cwiseProduct(inv_spacing_);
    const double fx = std::floor(u.x()), fy = std::floor(u.y()), fz = std::floor(u.z());
    const BSplineWeights bx = weights<Order>(u.x() - fx), by = weights<Order>(u.y() - fy), bz = weights<Order>(u.z() - fz);
    const long x0 = long(fx) - 1, y0 = long(fy) - 1, z0 = long(fz) - 1;
    const float* d = v_.data.data();
    const std::size_t sy = std::size_t(v_.nx), sz = std::size_t(v_.nx) * std::size_t(v_.ny);
    const bool inside = x0 >= 0 && y0 >= 0 && z0 >= 0 && x0 + 3 < v_.nx && y0 + 3 < v_.ny && z0 + 3 < v_.nz;
    int ix[4], iy[4], iz[4];
    if (!inside)
        for (int k = 0; k < 4; ++k) {
            ix[k] = int(std::clamp<long>(x0 + k, 0, v_.nx - 1));
            iy[k] = int(std::clamp<long>(y0 + k, 0, v_.ny - 1));
            iz[k] = int(std::clamp<long>(z0 + k, 0, v_.nz - 1));
        }
    const float* corner = inside ? d + std::size_t(z0) * sz + std::size_t(y0) * sy + std::size_t(x0) : nullptr;
    double r = 0, rx = 0, ry = 0, rz = 0, rxx = 0, ryy = 0, rzz = 0, rxy = 0, rxz = 0, ryz = 0;
    for (int c = 0; c < 4; ++c) {
        double p = 0, px = 0, py = 0, pxx = 0, pyy = 0, pxy = 0;
        for (int b = 0; b < 4; ++b) {
            double v0, v1, v2, v3;
            if (inside) {
                const float* row = corner + std::size_t(c) * sz + std::size_t(b) * sy;
                v0 = row[0], v1 = row[1], v2 = row[2], v3 = row[3];
            } else {
                const float* row = d + std::size_t(iz[c]) * sz + std::size_t(iy[b]) * sy;
                v0 = row[ix[0]], v1 = row[ix[1]], v2 = row[ix[2]], v3 = row[ix[3]];
            }
            const double q = bx.w[0] * v0 + bx.w[1] * v1 + bx.w[2] * v2 + bx.w[3] * v3;
            p += by.w[b] * q;
            if constexpr (Order >= 1) {
                const double qx = bx.d[0] * v0 + bx.d[1] * v1 + bx.d[2] * v2 + bx.d[3] * v3;
                px += by.w[b] * qx;
                py += by.d[b] * q;
                if constexpr (Order >= 2) {
                    const double qxx = bx.dd[0] * v0 + bx.dd[1] * v1 + bx.dd[2] * v2 + bx.dd[3] * v3;
                    pxx += by.w[b] * qxx;
                    pxy += by.d[b] * qx;
                    pyy += by.dd[b] * q;
                }
            }
        }
        r += bz.w[c] * p;
        if constexpr (Order >= 1) {
            rx += bz.w[c] * px;
            ry += bz.w[c] * py;
            rz += bz.d[c] * p;
            if constexpr (Order >= 2) {
                rxx += bz.w[c] * pxx;
                ryy += bz.w[c] * pyy;
                rxy += bz.w[c] * pxy;
                rxz += bz.d[c] * px;
                ryz += bz.d[c] * py;
                rzz += bz.dd[c] * p;
            }
        }
    }
    const Vec3& is = inv_spacing_;
    FieldSample s;
    s.value = r;
    if constexpr (Order >= 1) s.grad = Vec3(rx * is.x(), ry * is.y(), rz * is.z());
    if constexpr (Order >= 2) {
        s.hess(0, 0) = rxx * is.x() * is.x();
        s.hess(1, 1) = ryy * is.y() * is.y();
        s.hess(2, 2) = rzz * is.z() * is.z();
        s.hess(0, 1) = s.hess(1, 0) = rxy * is.x() * is.y();
        s.hess(0, 2) = s.hess(2, 0) = rxz * is.x() * is.z();
        s.hess(1, 2) = s.hess(2, 1) = ryz * is.y() * is.z();
    }
    return s;
}

FieldSample Field::sample(const Vec3& x) const { return evaluate<2>(x); }
FieldSample Field::value_gradient(const Vec3& x) const { return evaluate<1>(x); }
double Field::value(const Vec3& x) const { return evaluate<0>(x).value; }

Volume sample_field_at_voxels(const Volume& v)
{
    // Three separable passes of the [1 4 1] / 6 filter, clamped at the edges, each parallel over
    // z slices and written row by row so the inner loops vectorise. Same arithmetic at any thread
    // count.
    Volume out = v;
    std::vector<float> tmp(v.data.size());
    const std::size_t nx = std::size_t(v.nx), ny = std::size_t(v.ny), nz = std::size_t(v.nz), slice = nx * ny;
    auto filter3 = [](const float* a, const float* b, const float* c, float* dst, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) dst[i] = float((double(a[i]) + 4.0 * double(b[i]) + double(c[i])) / 6.0);
    };
    // x: within rows.
    tbb::parallel_for(std::size_t(0), nz, [&](std::size_t k) {
        for (std::size_t j = 0; j < ny; ++j) {
            const float* r = &out.data[k * slice + j * nx];
            float* d = &tmp[k * slice + j * nx];
            if (nx == 1) {
                d[0] = r[0];
                continue;
            }
            d[0] = float((5.0 * double(r[0]) + double(r[1])) / 6.0);
            filter3(r, r + 1, r + 2, d + 1, nx - 2);
            d[nx - 1] = float((double(r[nx - 2]) + 5.0 * double(r[nx - 1])) / 6.0);
        }
    });
    // y: rows j-1, j, j+1 of a slice.
    tbb::parallel_for(std::size_t(0), nz, [&](std::size_t k) {
        for (std::size_t j = 0; j < ny; ++j) {
            const std::size_t jm = j > 0 ? j - 1 : 0, jp = j + 1 < ny ? j + 1 : ny - 1;
            filter3(&tmp[k * slice + jm * nx], &tmp[k * slice + j * nx], &tmp[k * slice + jp * nx], &out.data[k * slice + j * nx], nx);
        }
    });
    // z: slices k-1, k, k+1.
    tbb::parallel_for(std::size_t(0), nz, [&](std::size_t k) {
        const std::size_t km = k > 0 ? k - 1 : 0, kp = k + 1 < nz ? k + 1 : nz - 1;
        filter3(&out.data[km * slice], &out.data[k * slice], &out.data[kp * slice], &tmp[k * slice], slice);
    });
    out.data.swap(tmp);
    return out;
}

}  // namespace homotex
