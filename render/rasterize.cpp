// Two passes over 32x32 pixel tiles. Visibility: each tile takes its triangles in scene order and
// keeps, per pixel, the nearest (ties: the earlier one). Shading: each covered pixel evaluates its
// triangle's attributes once, with the texture level from the analytic screen derivatives of the
// texture coordinates.
#include "render/rasterize.h"

#include "core/error.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

namespace homotex {

MipTexture::MipTexture(const Image& img)
{
    HOMOTEX_CHECK(img.width > 0 && img.height > 0 && img.channels > 0, "empty texture");
    levels_.push_back(img);
    while (levels_.back().width > 1 || levels_.back().height > 1) {
        const Image& a = levels_.back();
        Image b;
        b.width = std::max(1, a.width / 2);
        b.height = std::max(1, a.height / 2);
        b.channels = a.channels;
        b.pixels.assign(std::size_t(b.width) * std::size_t(b.height) * std::size_t(b.channels), 0.0f);
        // Texel (x, y) of the next level covers 2x, 2x+1 (and 2x+2 on the last column of an odd
        // width), likewise in y.
        tbb::parallel_for(0, b.height, [&](int y) {
            const int y0 = 2 * y, y1 = y == b.height - 1 ? a.height - 1 : std::min(a.height - 1, 2 * y + 1);
            for (int x = 0; x < b.width; ++x) {
                const int x0 = 2 * x, x1 = x == b.width - 1 ? a.width - 1 : std::min(a.width - 1, 2 * x + 1);
                float* dst = b.at(x, y);
                for (int yy = std::min(y0, a.height - 1); yy <= y1; ++yy)
                    for (int xx = std::min(x0, a.width - 1); xx <= x1; ++xx) {
                        const float* src = a.at(xx, yy);
                        for (int c = 0; c < b.channels; ++c) dst[c] += src[c];
                    }
                const float n = float((y1 - std::min(y0, a.height - 1) + 1) * (x1 - std::min(x0, a.width - 1) + 1));
                for (int c = 0; c < b.channels; ++c) dst[c] /= n;
            }
        });
        levels_.push_back(std::move(b));
    }
}

Color MipTexture::bilinear(int level, double u, double v) const
{
    const Image& im = levels_[std::size_t(level)];
    const double fx = std::clamp(u * im.width - 0.5, 0.0, double(im.width - 1));
    const double fy = std::clamp(v * im.height - 0.5, 0.0, double(im.height - 1));
    const int x0 = int(fx), y0 = int(fy);
    const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
    const double ax = fx - x0, ay = fy - y0;
    Color out{0, 0, 0, 1};
    const float *p00 = im.at(x0, y0), *p10 = im.at(x1, y0), *p01 = im.at(x0, y1), *p11 = im.at(x1, y1);
    const int ch = im.channels;
    auto get = [ch](const float* p, int c) -> double {
        if (ch >= 3) return c < ch ? p[c] : 1.0;
        return c < 3 ? p[0] : ch == 2 ? p[1] : 1.0;   // grey, grey + alpha
    };
    for (int c = 0; c < 4; ++c)
        out[std::size_t(c)] = float((1 - ay) * ((1 - ax) * get(p00, c) + ax * get(p10, c)) + ay * ((1 - ax) * get(p01, c) + ax * get(p11, c)));
    return out;
}

Color MipTexture::sample(double u, double v, double lod) const
{
    lod = std::clamp(lod, 0.0, double(levels() - 1));
    const int l0 = int(lod);
    const double f = lod - l0;
    const Color a = bilinear(l0, u, v);
    if (f == 0 || l0 + 1 >= levels()) return a;
    const Color b = bilinear(l0 + 1, u, v);
    Color out;
    for (int c = 0; c < 4; ++c) out[std::size_t(c)] = float((1 - f) * a[std::size_t(c)] + f * b[std::size_t(c)]);
    return out;
}

namespace {

// A triangle on screen: pixel coordinates and 1/z of its corners, and where it came from. A
// triangle cut by the near plane keeps the barycentric coordinates of its corners in the original.
struct ScreenTri {
    float x[3], y[3], w[3];
    std::uint32_t part, tri;
    std::int32_t clip = -1;   // index into the clipped corners' barycentrics, or -1
};

struct CameraSpace {
    CameraFrame f;
    double scale;   // pixels per unit of x/z
    double cx, cy;
    double near;
};

}   // namespace

MeshRenderer::MeshRenderer(const GltfScene& scene) : scene_(scene), mips_(scene.asset.textures.size())
{
    for (std::size_t i = 0; i < mips_.size(); ++i)
        if (scene.asset.textures[i].width > 0) mips_[i] = std::make_unique<MipTexture>(scene.asset.textures[i]);
}

Image rasterize(const GltfScene& scene, const RasterOptions& opt, RasterStats* stats) { return MeshRenderer(scene).draw(opt, stats); }

namespace {

// The screen triangles in scene order: each part's triangles in camera space, cut by the near
// plane where they cross it (a clipped triangle keeps its corners' barycentrics in clip_bary).
struct ScreenTris {
    std::vector<ScreenTri> tris;
    std::vector<std::array<Vec3, 3>> clip_bary;   // per clipped triangle: its corners' barycentrics
};

ScreenTris screen_triangles(const GltfScene& scene, const CameraSpace& cs, RasterStats& st)
{
    ScreenTris out;
    std::vector<ScreenTri>& tris = out.tris;
    std::vector<std::array<Vec3, 3>>& clip_bary = out.clip_bary;
    // Camera space of every vertex, then the screen triangles.
    std::vector<std::vector<Vec3>> cam(scene.asset.parts.size());
    for (std::size_t p = 0; p < cam.size(); ++p) {
        const Mesh& m = scene.asset.parts[p];
        cam[p].resize(m.vertex_count());
        tbb::parallel_for(std::size_t(0), m.vertex_count(), [&](std::size_t i) {
            const Vec3 d = mesh_vertex(m, std::uint32_t(i)) - cs.f.eye;
            cam[p][i] = Vec3(d.dot(cs.f.right), d.dot(cs.f.down), d.dot(cs.f.forward));
        });
    }
    auto emit = [&](const Vec3 c[3], std::uint32_t part, std::uint32_t tri, const Vec3* bary) {
        ScreenTri s;
        for (int k = 0; k < 3; ++k) {
            s.x[k] = float(cs.cx + cs.scale * c[k].x() / c[k].z());
            s.y[k] = float(cs.cy + cs.scale * c[k].y() / c[k].z());
            s.w[k] = float(1 / c[k].z());
        }
        s.part = part, s.tri = tri;
        if (bary) {
            s.clip = std::int32_t(clip_bary.size());
            clip_bary.push_back({bary[0], bary[1], bary[2]});
        }
        tris.push_back(s);
    };
    for (std::size_t p = 0; p < cam.size(); ++p) {
        const Mesh& m = scene.asset.parts[p];
        for (std::size_t t = 0; t < m.triangle_count(); ++t) {
            Vec3 c[3];
            int behind = 0;
            for (int k = 0; k < 3; ++k) {
                c[k] = cam[p][m.indices[3 * t + std::size_t(k)]];
                behind += c[k].z() <= cs.near;
            }
            if (behind == 3) continue;
            if (behind == 0) {
                emit(c, std::uint32_t(p), std::uint32_t(t), nullptr);
                continue;
            }
            // Cut by the near plane (Sutherland-Hodgman on one plane): a triangle or a quad.
            ++st.clipped;
            Vec3 poly[4], bary[4];
            int n = 0;
            const Vec3 e[3] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
            for (int k = 0; k < 3; ++k) {
                const int j = (k + 1) % 3;
                const bool ink = c[k].z() > cs.near, inj = c[j].z() > cs.near;
                if (ink) poly[n] = c[k], bary[n] = e[k], ++n;
                if (ink != inj) {
                    const double s = (cs.near - c[k].z()) / (c[j].z() - c[k].z());
                    poly[n] = c[k] + s * (c[j] - c[k]);
                    poly[n].z() = std::max(poly[n].z(), cs.near * (1 + 1e-9));
                    bary[n] = e[k] + s * (e[j] - e[k]);
                    ++n;
                }
            }
            for (int k = 1; k + 1 < n; ++k) {
                const Vec3 cc[3] = {poly[0], poly[k], poly[k + 1]};
                const Vec3 bb[3] = {bary[0], bary[k], bary[k + 1]};
                emit(cc, std::uint32_t(p), std::uint32_t(t), bb);
            }
        }
    }

    return out;
}

constexpr int tile = 32;

// Bins of tile x tile pixels of a W x H image, each listing its triangles in scene order.
std::vector<std::vector<std::uint32_t>> bin_triangles(const std::vector<ScreenTri>& tris, int W, int H, RasterStats& st)
{
    const int tx = (W + tile - 1) / tile, ty = (H + tile - 1) / tile;
    std::vector<std::vector<std::uint32_t>> bins(std::size_t(tx) * std::size_t(ty));
    for (std::size_t i = 0; i < tris.size(); ++i) {
        const ScreenTri& s = tris[i];
        const double x0 = std::min({s.x[0], s.x[1], s.x[2]}), x1 = std::max({s.x[0], s.x[1], s.x[2]});
        const double y0 = std::min({s.y[0], s.y[1], s.y[2]}), y1 = std::max({s.y[0], s.y[1], s.y[2]});
        // Pixel centres x + 0.5 within [x0, x1].
        const int px0 = std::max(0, int(std::ceil(x0 - 0.5))), px1 = std::min(W - 1, int(std::floor(x1 - 0.5)));
        const int py0 = std::max(0, int(std::ceil(y0 - 0.5))), py1 = std::min(H - 1, int(std::floor(y1 - 0.5)));
        if (px0 > px1 || py0 > py1) continue;
        ++st.triangles;
        for (int by = py0 / tile; by <= py1 / tile; ++by)
            for (int bx = px0 / tile; bx <= px1 / tile; ++bx) bins[std::size_t(by) * std::size_t(tx) + std::size_t(bx)].push_back(std::uint32_t(i));
    }
    return bins;
}

// The w x h image averaging K x K sub-pixels each (colour over the covered ones, alpha their share).
Image downsample(const Image& sub, int K, int w, int h)
{
    Image img;
    img.width = w, img.height = h, img.channels = 4;
    img.pixels.assign(std::size_t(img.width) * std::size_t(img.height) * 4, 0.0f);
    tbb::parallel_for(0, img.height, [&](int y) {
        for (int x = 0; x < img.width; ++x) {
            double acc[4] = {0, 0, 0, 0};
            for (int j = 0; j < K; ++j)
                for (int i = 0; i < K; ++i) {
                    const float* p = sub.at(x * K + i, y * K + j);
                    for (int k = 0; k < 4; ++k) acc[k] += p[k];   // colour is zero where uncovered
                }
            float* dst = img.at(x, y);
            if (acc[3] > 0)
                for (int k = 0; k < 3; ++k) dst[k] = float(acc[k] / acc[3]);
            dst[3] = float(acc[3] / (K * K));
        }
    });
    return img;
}

}   // namespace

Image MeshRenderer::draw(const RasterOptions& opt, RasterStats* stats) const
{
    const GltfScene& scene = scene_;
    const auto& mips = mips_;
    HOMOTEX_CHECK(opt.width > 0 && opt.height > 0 && opt.samples > 0, "image size");
    const int K = opt.samples, W = opt.width * K, H = opt.height * K;
    CameraSpace cs;
    cs.f = camera_frame(opt.camera);
    cs.scale = H / (2 * cs.f.tan_half);
    cs.cx = 0.5 * W, cs.cy = 0.5 * H;
    cs.near = 1e-4 * std::max(1e-12, (opt.camera.target - opt.camera.eye).norm());

    RasterStats st;
    const ScreenTris screen = screen_triangles(scene, cs, st);
    const std::vector<ScreenTri>& tris = screen.tris;
    const std::vector<std::array<Vec3, 3>>& clip_bary = screen.clip_bary;
    const int tx = (W + tile - 1) / tile, ty = (H + tile - 1) / tile;
    const std::vector<std::vector<std::uint32_t>> bins = bin_triangles(tris, W, H, st);

    // Visibility per tile.
    constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> id(std::size_t(W) * std::size_t(H), none);
    std::atomic<long> done{0}, covered{0};
    std::mutex progress_mutex;
    const long total = 2L * tx * ty;
    auto tick = [&] {
        const long d = ++done;
        if (opt.progress && d % 8 == 0) {
            std::unique_lock lock(progress_mutex, std::try_to_lock);
            if (lock) opt.progress(double(d) / double(total));
        }
    };
    tbb::parallel_for(0, tx * ty, [&](int ti) {
        const int X0 = (ti % tx) * tile, Y0 = (ti / tx) * tile;
        const int X1 = std::min(W, X0 + tile), Y1 = std::min(H, Y0 + tile);
        float depth[tile * tile];
        std::fill(depth, depth + tile * tile, 0.0f);   // 1/z: larger is nearer, 0 is infinitely far
        for (std::uint32_t i : bins[std::size_t(ti)]) {
            const ScreenTri& s = tris[i];
            const double ax = s.x[0], ay = s.y[0], bx = s.x[1], by = s.y[1], cx = s.x[2], cy = s.y[2];
            const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
            if (area == 0) continue;
            const double sgn = area > 0 ? 1 : -1;
            // Edge k is opposite corner k; the top-left rule (for either winding) decides pixels on it.
            const double ex[3] = {cx - bx, ax - cx, bx - ax}, ey[3] = {cy - by, ay - cy, by - ay};
            const double ox[3] = {bx, cx, ax}, oy[3] = {by, cy, ay};
            bool tl[3];
            for (int k = 0; k < 3; ++k) {
                const double dx = sgn * ex[k], dy = sgn * ey[k];
                tl[k] = (dy == 0 && dx < 0) || dy > 0;   // y down: a top edge runs left, a left edge runs down
            }
            const int px0 = std::max(X0, int(std::ceil(std::min({ax, bx, cx}) - 0.5)));
            const int px1 = std::min(X1 - 1, int(std::floor(std::max({ax, bx, cx}) - 0.5)));
            const int py0 = std::max(Y0, int(std::ceil(std::min({ay, by, cy}) - 0.5)));
            const int py1 = std::min(Y1 - 1, int(std::floor(std::max({ay, by, cy}) - 0.5)));
            for (int y = py0; y <= py1; ++y)
                for (int x = px0; x <= px1; ++x) {
                    const double qx = x + 0.5, qy = y + 0.5;
                    double l[3];
                    bool inside = true;
                    for (int k = 0; k < 3 && inside; ++k) {
                        l[k] = sgn * (ex[k] * (qy - oy[k]) - ey[k] * (qx - ox[k]));
                        inside = l[k] > 0 || (l[k] == 0 && tl[k]);
                    }
                    if (!inside) continue;
                    const double a = std::abs(area);
                    const float w = float((l[0] * s.w[0] + l[1] * s.w[1] + l[2] * s.w[2]) / a);
                    float& d = depth[(y - Y0) * tile + (x - X0)];
                    if (w > d) {
                        d = w;
                        id[std::size_t(y) * std::size_t(W) + std::size_t(x)] = i;
                    }
                }
        }
        tick();
    });

    // Shading of the sub-pixels, then the average per pixel.
    Image sub;
    sub.width = W, sub.height = H, sub.channels = 4;
    sub.pixels.assign(std::size_t(W) * std::size_t(H) * 4, 0.0f);
    tbb::parallel_for(0, tx * ty, [&](int ti) {
        const int X0 = (ti % tx) * tile, Y0 = (ti / tx) * tile;
        long cov = 0;
        for (int y = Y0; y < std::min(H, Y0 + tile); ++y)
            for (int x = X0; x < std::min(W, X0 + tile); ++x) {
                const std::uint32_t i = id[std::size_t(y) * std::size_t(W) + std::size_t(x)];
                if (i == none) continue;
                ++cov;
                const ScreenTri& s = tris[i];
                const Mesh& m = scene.asset.parts[s.part];
                // Perspective-correct barycentrics in the original triangle at a screen point.
                auto bary = [&](double qx, double qy) {
                    const double ax = s.x[0], ay = s.y[0], bx = s.x[1], by = s.y[1], cx = s.x[2], cy = s.y[2];
                    const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
                    const double l1 = ((qx - ax) * (cy - ay) - (qy - ay) * (cx - ax)) / area;
                    const double l2 = ((bx - ax) * (qy - ay) - (by - ay) * (qx - ax)) / area;
                    const double l0 = 1 - l1 - l2;
                    Vec3 b(l0 * s.w[0], l1 * s.w[1], l2 * s.w[2]);
                    b /= b.sum();
                    if (s.clip >= 0) {
                        const auto& cb = clip_bary[std::size_t(s.clip)];
                        b = b[0] * cb[0] + b[1] * cb[1] + b[2] * cb[2];
                    }
                    return b;
                };
                const std::uint32_t* tri = &m.indices[3 * std::size_t(s.tri)];
                const Vec3 b = bary(x + 0.5, y + 0.5);
                Color c{1, 1, 1, 1};
                const int ti_tex = scene.texture_of[s.part];
                if (ti_tex >= 0 && mips[std::size_t(ti_tex)]) {
                    auto uv = [&](const Vec3& bb) {
                        Eigen::Vector2d r = Eigen::Vector2d::Zero();
                        for (int k = 0; k < 3; ++k) r += bb[k] * Eigen::Vector2d(m.uvs[2 * tri[k]], m.uvs[2 * tri[k] + 1]);
                        return r;
                    };
                    const MipTexture& mt = *mips[std::size_t(ti_tex)];
                    const Eigen::Vector2d t0 = uv(b), tx1 = uv(bary(x + 1.5, y + 0.5)), ty1 = uv(bary(x + 0.5, y + 1.5));
                    const Eigen::Vector2d size(mt.level(0).width, mt.level(0).height);
                    const double rho = std::max((tx1 - t0).cwiseProduct(size).norm(), (ty1 - t0).cwiseProduct(size).norm());
                    c = mt.sample(t0.x(), t0.y(), rho > 0 ? std::log2(rho) : 0.0);
                }
                const Color& base = scene.base_colour[s.part];
                for (int k = 0; k < 3; ++k) c[std::size_t(k)] *= base[std::size_t(k)];
                if (opt.shading == Shading::lambert) {
                    Vec3 n = Vec3::Zero();
                    if (m.normals.size() == m.positions.size()) {
                        for (int k = 0; k < 3; ++k) n += b[k] * Vec3(m.normals[3 * tri[k]], m.normals[3 * tri[k] + 1], m.normals[3 * tri[k] + 2]);
                    } else {
                        auto P = [&](int k) { return mesh_vertex(m, tri[k]); };
                        n = (P(1) - P(0)).cross(P(2) - P(0));
                    }
                    if (n.norm() > 0) n.normalize();
                    const double l = lambert_factor(n, -ray_direction(cs.f, W, H, x + 0.5, y + 0.5));
                    for (int k = 0; k < 3; ++k) c[std::size_t(k)] = float(c[std::size_t(k)] * l);
                }
                float* dst = sub.at(x, y);
                for (int k = 0; k < 3; ++k) dst[k] = c[std::size_t(k)];
                dst[3] = 1;
            }
        covered += cov;
        tick();
    });
    st.covered_pixels = covered;
    if (stats) *stats = st;
    if (K == 1) return sub;
    return downsample(sub, K, opt.width, opt.height);
}

}   // namespace homotex
