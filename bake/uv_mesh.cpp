#include "bake/uv_mesh.h"

#include <bit>
#include <unordered_map>

namespace homotex {

std::vector<Mesh> atlas_meshes(const Mesh& m, const Atlas& atlas)
{
    std::vector<Mesh> parts(atlas.pages.size());
    struct Key {
        std::uint32_t v, x, y;
        bool operator==(const Key&) const = default;
    };
    struct Hash {
        std::size_t operator()(const Key& k) const { return (std::size_t(k.v) * 0x9e3779b97f4a7c15ull) ^ (std::size_t(k.x) << 21) ^ k.y; }
    };
    std::vector<std::unordered_map<Key, std::uint32_t, Hash>> ids(parts.size());
    const bool normals = m.normals.size() == m.positions.size();
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const std::size_t page = std::size_t(atlas.charts[atlas.triangle_chart[t]].page);
        Mesh& p = parts[page];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[3 * t + std::size_t(k)];
            const float x = atlas.corners[6 * t + 2 * std::size_t(k)], y = atlas.corners[6 * t + 2 * std::size_t(k) + 1];
            const Key key{v, std::bit_cast<std::uint32_t>(x), std::bit_cast<std::uint32_t>(y)};
            auto [it, fresh] = ids[page].emplace(key, std::uint32_t(p.vertex_count()));
            if (fresh) {
                for (int c = 0; c < 3; ++c) p.positions.push_back(m.positions[3 * v + std::size_t(c)]);
                if (normals)
                    for (int c = 0; c < 3; ++c) p.normals.push_back(m.normals[3 * v + std::size_t(c)]);
                p.uvs.push_back(x / float(atlas.pages[page][0]));
                p.uvs.push_back(y / float(atlas.pages[page][1]));
            }
            p.indices.push_back(it->second);
        }
    }
    return parts;
}

}  // namespace homotex
