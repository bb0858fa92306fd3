// The atlas's stages, which build_atlas (bake/atlas.h) runs in order: conformal disks, unfolding,
// orienting, packing. Internal to bake/; what each algorithm does is told at the top of its file
// (atlas_conformal.cpp, atlas_unfold.cpp, atlas_pack.cpp).
#pragma once

#include "bake/atlas.h"

#include <Eigen/Dense>

#include <cstdint>
#include <string>
#include <vector>

namespace homotex::atlas_detail {

// The layout while charts are made: per triangle its chart (-1 while free) and its three corners
// in the chart's plane, in texels.
struct ChartLayout {
    const Mesh& m;
    const std::vector<std::int64_t>& nb;   // edge_neighbours(m)
    std::vector<std::int64_t> chart_of;
    std::vector<Eigen::Vector2d> uv;
};

// AtlasOptions with the radii limited to what a page can hold: a chart within half a page of its
// seed, a disk within 0.9 of that.
AtlasOptions limited_radii(const AtlasOptions& opt);

// Conformal charts in rounds (none when opt.disk_radius is 0): the triangles one round's layouts
// refuse, and the disks too small to lay out, go to the next round's disks, seeded twice as
// densely. Appends the charts to `charts`; `done` counts the triangles placed (for progress).
void conformal_charts(ChartLayout& lay, const AtlasOptions& opt, std::vector<Chart>& charts, std::size_t& done);

// Each chart in `charts` grown by unfolding into the free triangles around it, then every
// triangle still free in a chart of its own, unfolded from it.
void unfold_charts(ChartLayout& lay, const AtlasOptions& opt, std::vector<Chart>& charts, std::size_t& done);

// Each chart turned so its principal axis runs along x and moved to the origin with the gutter
// around it; its width and height set. Deterministic (the axis's sign fixed).
void orient_charts(std::vector<Chart>& charts, std::vector<Eigen::Vector2d>& uv, int gutter);

// The charts packed onto pages (at.charts' page, x, y; at.pages; at.owner). Throws InputError
// naming `source` for a chart larger than a page or an atlas past opt.max_pages.
void pack_charts(Atlas& at, const std::vector<Eigen::Vector2d>& uv, const AtlasOptions& opt, const std::string& source);

}   // namespace homotex::atlas_detail
