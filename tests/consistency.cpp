#include "consistency.h"

#include "render/mesh_probe.h"
#include "render/rasterize.h"
#include "render/raycast.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

namespace homotex::test {

double percentile_of(std::vector<double> v, double p)
{
    if (v.empty()) return std::nan("");
    const std::size_t k = std::min(v.size() - 1, std::size_t(p / 100 * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

namespace {
double diff8(const Color& a, const float* b)
{
    double m = 0;
    for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(double(a[std::size_t(c)]) - double(b[c])));
    return 255 * m;
}
double diff8(const Color& a, const Color& b) { return diff8(a, b.data()); }
}   // namespace

Consistency check_consistency(const GltfScene& asset, const LevelSet& ls, const Field* mf, const MappingParams& map, const Image& pattern, const Camera& cam,
                              int n, std::uint64_t seed)
{
    Consistency r;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(0, 1);
    const Volume& v = ls.field.volume();
    const ValueBlocks blocks(v);
    const double h = ls.field.min_spacing();
    std::vector<std::size_t> first(asset.asset.parts.size() + 1, 0);
    for (std::size_t p = 0; p < asset.asset.parts.size(); ++p) first[p + 1] = first[p] + asset.asset.parts[p].triangle_count();

    for (int i = 0; i < n; ++i) {
        ++r.texels_tried;
        const std::size_t g = std::min(first.back() - 1, std::size_t(U(rng) * double(first.back())));
        const std::size_t p = std::size_t(std::upper_bound(first.begin(), first.end(), g) - first.begin()) - 1;
        const std::size_t t = g - first[p];
        const Mesh& m = asset.asset.parts[p];
        const Image& page = asset.asset.textures[std::size_t(asset.texture_of[p])];
        const std::uint32_t* tri = &m.indices[3 * t];
        Vec2 q[3];
        for (int k = 0; k < 3; ++k) q[k] = Vec2(m.uvs[2 * tri[k]] * page.width, m.uvs[2 * tri[k] + 1] * page.height);
        // A random point of the triangle, then the texel holding it; kept if the texel's centre is inside.
        double a = U(rng), b = U(rng);
        if (a + b > 1) a = 1 - a, b = 1 - b;
        const Vec2 s = q[0] + a * (q[1] - q[0]) + b * (q[2] - q[0]);
        const int tx = int(std::floor(s.x())), ty = int(std::floor(s.y()));
        if (tx < 0 || ty < 0 || tx >= page.width || ty >= page.height) continue;
        const Vec2 c(tx + 0.5, ty + 0.5);
        const Vec2 e0 = q[1] - q[0], e1 = q[2] - q[0], d = c - q[0];
        const double den = e0.x() * e1.y() - e0.y() * e1.x();
        if (den == 0) continue;
        const double b1 = (d.x() * e1.y() - d.y() * e1.x()) / den, b2 = (e0.x() * d.y() - e0.y() * d.x()) / den, b0 = 1 - b1 - b2;
        if (b0 < 0 || b1 < 0 || b2 < 0) continue;
        const Vec3 V[3] = {mesh_vertex(m, tri[0]), mesh_vertex(m, tri[1]), mesh_vertex(m, tri[2])};
        const Vec3 X = b0 * V[0] + b1 * V[1] + b2 * V[2];
        std::optional<RayHit> hit;
        if (const int face = beyond_face(v, X); face >= 0) {
            // A cap texel (beyond the grid's border, where the surface meets it): the ray comes in
            // through the face, against its outward normal.
            const Vec3 nrm = face_frame(face).N;
            const Vec3 o = X + 0.5 * h * nrm;
            const auto span = grid_interval(v, o, -nrm);
            if (!span) continue;
            hit = first_crossing(ls, blocks, o, -nrm, (*span)[0], (*span)[1], 0.5 * h);
            if (hit && hit->cap_axis < 0) continue;   // the level set comes first: not this texel's
        } else {
            const auto fr = mapping_frame(ls, nullptr, map.box, X);
            if (!fr) continue;
            const Vec3 o = fr->P + 0.5 * h * fr->N;
            hit = first_crossing(ls, blocks, o, -fr->N, 0, h, 0.5 * h);
        }
        if (!hit) continue;
        const Color col = hit_colour(ls, mf, map, pattern, *hit);
        r.texel_vs_ray.push_back(diff8(col, page.at(tx, ty)));
    }

    const MeshProbe probe(asset.asset.parts);
    std::vector<std::unique_ptr<MipTexture>> mips;
    for (const Image& im : asset.asset.textures) mips.push_back(std::make_unique<MipTexture>(im));
    const CameraFrame cf = camera_frame(cam);
    for (int i = 0; i < n; ++i) {
        ++r.rays_tried;
        const Vec3 d = ray_direction(cf, 256, 256, 256 * U(rng), 256 * U(rng));
        const auto span = grid_interval(v, cf.eye, d);
        if (!span) continue;
        const auto hit = first_crossing(ls, blocks, cf.eye, d, (*span)[0], (*span)[1], 0.5 * h);
        if (!hit || hit->cap_axis >= 0) continue;
        const MeshPoint mp = probe.nearest(hit->P);
        if (mp.distance > 0.25 * h) continue;   // a part of the level set the mesh does not have (--keep)
        const Vec2 uv = probe.uv(mp);
        const Color tex = mips[std::size_t(asset.texture_of[mp.part])]->bilinear(0, uv.x(), uv.y());
        r.ray_vs_texture.push_back(diff8(hit_colour(ls, mf, map, pattern, *hit), tex));
    }
    return r;
}

}   // namespace homotex::test
