#include "extract/components.h"

#include "core/error.h"

#include <numeric>
#include <vector>

namespace homotex {

ComponentFilter parse_keep(const std::string& s, const std::string& what)
{
    ComponentFilter f;
    if (s == "all") return f;
    if (s == "largest") {
        f.keep = ComponentFilter::Keep::largest;
        return f;
    }
    try {
        std::size_t used = 0;
        const long long n = std::stoll(s, &used);
        if (used == s.size() && n >= 0) {
            f.keep = ComponentFilter::Keep::at_least;
            f.min_triangles = std::size_t(n);
            return f;
        }
    } catch (const std::exception&) {
    }
    throw InputError(what, "use all, largest or a triangle count, got '" + s + "'");
}

Mesh filter_components(const Mesh& m, const ComponentFilter& f, ComponentReport* report)
{
    const std::size_t V = m.vertex_count(), F = m.triangle_count();
    std::vector<std::uint32_t> parent(V);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (std::size_t t = 0; t < F; ++t) {
        const std::uint32_t a = find(m.indices[3 * t]);
        parent[find(m.indices[3 * t + 1])] = a;
        parent[find(m.indices[3 * t + 2])] = a;
    }
    std::vector<std::size_t> size(V, 0);
    for (std::size_t t = 0; t < F; ++t) ++size[find(m.indices[3 * t])];
    std::size_t components = 0, best = 0;
    std::uint32_t best_root = 0;
    // The largest component; ties go to the one whose first triangle comes first.
    for (std::size_t t = 0; t < F; ++t) {
        const std::uint32_t r = find(m.indices[3 * t]);
        if (size[r] > best) best = size[r], best_root = r;
    }
    for (std::size_t v = 0; v < V; ++v) components += find(std::uint32_t(v)) == v && size[v] > 0;
    auto keep = [&](std::uint32_t root) {
        switch (f.keep) {
        case ComponentFilter::Keep::all: return true;
        case ComponentFilter::Keep::largest: return root == best_root;
        case ComponentFilter::Keep::at_least: return size[root] >= f.min_triangles;
        }
        return true;
    };
    Mesh out;
    std::vector<std::uint32_t> remap(V, 0xffffffffu);
    std::vector<std::uint8_t> kept_root(V, 0);
    std::size_t dropped = 0;
    for (std::size_t t = 0; t < F; ++t) {
        const std::uint32_t r = find(m.indices[3 * t]);
        if (!keep(r)) {
            ++dropped;
            continue;
        }
        kept_root[r] = 1;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[3 * t + std::size_t(k)];
            if (remap[v] == 0xffffffffu) {
                remap[v] = std::uint32_t(out.vertex_count());
                out.positions.insert(out.positions.end(), &m.positions[3 * v], &m.positions[3 * v] + 3);
                if (!m.normals.empty()) out.normals.insert(out.normals.end(), &m.normals[3 * v], &m.normals[3 * v] + 3);
                if (!m.uvs.empty()) out.uvs.insert(out.uvs.end(), &m.uvs[2 * v], &m.uvs[2 * v] + 2);
            }
            out.indices.push_back(remap[v]);
        }
    }
    if (report) {
        report->components = components;
        report->kept = std::size_t(std::accumulate(kept_root.begin(), kept_root.end(), 0));
        report->triangles_dropped = dropped;
    }
    return out;
}

}   // namespace homotex
