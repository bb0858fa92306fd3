#include "bake/uv_mesh.h"

#include <bit>
#include <unordered_map>

namespace homotex {

CreaseNormals crease_normals(const Mesh& m)
{
    CreaseNormals r;
    r.group.assign(m.indices.size(), 0);
    r.normal.assign(3 * m.indices.size(), 0.0f);
    auto P = [&](std::uint32_t i) { return mesh_vertex(m, i); };
    // Each vertex's corners, in triangle order.
    const std::size_t nv = m.vertex_count();
    std::vector<std::uint32_t> first(nv + 1, 0), corner(m.indices.size());
    for (std::uint32_t v : m.indices) ++first[v + 1];
    for (std::size_t i = 0; i < nv; ++i) first[i + 1] += first[i];
    std::vector<std::uint32_t> at(first.begin(), first.end() - 1);
    for (std::size_t c = 0; c < m.indices.size(); ++c) corner[at[m.indices[c]]++] = std::uint32_t(c);
    std::vector<Vec3> face(m.triangle_count());
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const std::uint32_t* c = &m.indices[3 * t];
        face[t] = (P(c[1]) - P(c[0])).cross(P(c[2]) - P(c[0]));   // area-weighted
    }
    struct Cluster {
        Vec3 seed, sum;
    };
    std::vector<Cluster> clusters;
    for (std::size_t v = 0; v < nv; ++v) {
        const Vec3 n(m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]);
        clusters.clear();
        for (std::uint32_t i = first[v]; i < first[v + 1]; ++i) {
            const Vec3& fn = face[corner[i] / 3];
            if (!(fn.squaredNorm() > 0)) continue;
            const Vec3 u = fn.normalized();
            if (n.dot(u) >= crease_cosine) continue;
            std::size_t k = 0;
            while (k < clusters.size() && clusters[k].seed.dot(u) < cluster_cosine) ++k;
            if (k == clusters.size()) clusters.push_back({u, Vec3::Zero()});
            if (k >= 255) continue;   // (no real crease has so many sides; the corner keeps the vertex normal)
            clusters[k].sum += fn;
            r.group[corner[i]] = std::uint8_t(k + 1);
        }
        for (std::uint32_t i = first[v]; i < first[v + 1]; ++i)
            if (const std::uint8_t g = r.group[corner[i]]) {
                const Vec3 u = clusters[g - 1u].sum.normalized();
                for (int c = 0; c < 3; ++c) r.normal[3 * std::size_t(corner[i]) + std::size_t(c)] = float(u[c]);
            }
    }
    return r;
}

std::vector<Mesh> atlas_meshes(const Mesh& m, const Atlas& atlas)
{
    std::vector<Mesh> parts(atlas.pages.size());
    struct Key {
        std::uint32_t v, x, y;
        std::uint8_t crease;
        bool operator==(const Key&) const = default;
    };
    struct Hash {
        std::size_t operator()(const Key& k) const
        {
            return (std::size_t(k.v) * 0x9e3779b97f4a7c15ull) ^ (std::size_t(k.x) << 21) ^ k.y ^ (std::size_t(k.crease) << 56);
        }
    };
    std::vector<std::unordered_map<Key, std::uint32_t, Hash>> ids(parts.size());
    const bool normals = m.normals.size() == m.positions.size();
    const CreaseNormals creases = normals ? crease_normals(m) : CreaseNormals{};
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const std::size_t page = std::size_t(atlas.charts[atlas.triangle_chart[t]].page);
        Mesh& p = parts[page];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[3 * t + std::size_t(k)];
            const float x = atlas.corners[6 * t + 2 * std::size_t(k)], y = atlas.corners[6 * t + 2 * std::size_t(k) + 1];
            const std::size_t corner = 3 * t + std::size_t(k);
            const std::uint8_t crease = normals ? creases.group[corner] : 0;
            const Key key{v, std::bit_cast<std::uint32_t>(x), std::bit_cast<std::uint32_t>(y), crease};
            auto [it, fresh] = ids[page].emplace(key, std::uint32_t(p.vertex_count()));
            if (fresh) {
                for (int c = 0; c < 3; ++c) p.positions.push_back(m.positions[3 * v + std::size_t(c)]);
                if (normals)
                    for (int c = 0; c < 3; ++c) p.normals.push_back(crease ? creases.normal[3 * corner + std::size_t(c)] : m.normals[3 * v + std::size_t(c)]);
                p.uvs.push_back(x / float(atlas.pages[page][0]));
                p.uvs.push_back(y / float(atlas.pages[page][1]));
            }
            p.indices.push_back(it->second);
        }
    }
    return parts;
}

}   // namespace homotex
