#include "bake/bake.h"

#include "bake/uv_mesh.h"
#include "core/error.h"
#include "core/memory.h"
#include "core/timer.h"

#include <cmath>
#include <sstream>

namespace homotex {

namespace {
// The automatic texel size's limits (docs/bake.md, "The texel size").
using defaults::texels_per_instance_least;
constexpr double usual_utilization = 0.6;   // what the packing reaches on scans (0.61-0.63 on the head)
// The memory a page texel takes after the atlas's owner map (its float colour, the seam solve, the
// 8-bit page and its PNG): peak resident memory over page texels, measured (docs/measurements.md).
constexpr std::uint64_t bytes_per_page_texel = 32;
}   // namespace

Image bake_pattern(const Image& pattern, double texel, double pattern_size)
{
    // Seam error p99 on the head: 11.4 with a one-texel box, 8.2 with two, 6.7 with 2.5
    // (docs/bake.md).
    constexpr double footprint_texels = 2.5;
    return prefilter_pattern(pattern, texel / pattern_size * (pattern.width - 1), footprint_texels);
}

namespace {

// Everything but the texel evaluation, which `texels` does with the atlas, the prefiltered pattern
// and the options.
template <class Texels>
BakeResult bake_mesh(const Mesh& m, const Image& pattern, const BakeParams& p, const std::string& source, const Texels& texels, const Box* grid)
{
    HOMOTEX_CHECK(p.pattern_size > 0, "pattern size");
    BakeResult r;
    auto progress = [&](const char* stage) {
        return [&p, stage](double f) {
            if (p.progress) p.progress(stage, f);
        };
    };

    // Texel size (docs/bake.md, "The texel size"): unless told, the finer of 64 texels per pattern
    // instance and the size that fills one page at the utilization packing usually reaches, but no
    // finer than one texel per pattern pixel; raised until the atlas fits the page budget.
    const bool automatic = !(p.texel_size > 0);
    const double page = double(p.max_texture) * p.max_texture;
    const double area = surface_area(m);
    const double coarsest = p.pattern_size / texels_per_instance_least;
    const double finest = p.pattern_size / std::max(1, std::max(pattern.width, pattern.height));
    double texel = p.texel_size;
    if (automatic) {
        texel = std::max(finest, std::min(coarsest, std::sqrt(area / (page * usual_utilization))));
        const double pages = area / (texel * texel) / usual_utilization / page;
        if (pages > p.auto_max_pages) texel *= std::sqrt(pages / p.auto_max_pages);
    }
    Stopwatch clock;
    AtlasOptions ao;
    ao.max_texture = p.max_texture;
    ao.gutter = p.gutter;
    ao.progress = progress("atlas");
    bool refit = automatic;   // one retry where the page-filling texel spills a sliver onto a second page
    for (;;) {
        ao.texel_size = texel;
        r.atlas = build_atlas(m, ao, source);
        if (automatic && int(r.atlas.pages.size()) > p.auto_max_pages) {
            texel *= defaults::texel_raise;
            continue;
        }
        // The page-filling texel spilled at most a quarter page onto a second one (the packing
        // reached less than usual_utilization): the texel that fits one page, once.
        const std::size_t n = r.atlas.pages.size();
        if (refit && n == 2 && texel < coarsest && 4 * r.atlas.pages[1][1] <= p.max_texture) {
            refit = false;
            const double spill = double(r.atlas.pages[1][0]) * r.atlas.pages[1][1] / page;
            texel = std::min(coarsest, texel * std::sqrt(1 + spill) * 1.02);
            continue;
        }
        break;
    }
    if (automatic && texel > coarsest * 1.0001 && p.warn) {
        std::ostringstream s;
        s << "texel size raised to " << texel << " (" << p.pattern_size / texel << " texels per pattern instance, fewer than " << texels_per_instance_least
          << ") to keep the atlas within " << p.auto_max_pages << " pages of " << p.max_texture << "; --texel-size or --max-texture choose otherwise";
        p.warn(s.str());
    }
    r.stats.texel_size = texel;
    r.stats.seconds_atlas = clock.lap();
    const std::uint64_t page_count = page_texels(r.atlas);
    check_memory(source, page_count * bytes_per_page_texel,
                 "the pages (" + std::to_string(r.atlas.pages.size()) + " pages, " + std::to_string(page_count) + " texels)");

    // The pattern averaged over a texel's footprint: one texel spans texel / pattern_size of an
    // instance, which the size-preserving mapping keeps nearly constant over the surface.
    clock.lap();
    r.stats.pattern_pixels_per_texel = texel / p.pattern_size * (pattern.width - 1);
    const Image filtered = bake_pattern(pattern, texel, p.pattern_size);
    r.stats.prefiltered_width = filtered.width;
    r.stats.prefiltered_height = filtered.height;
    TexelBakeOptions to;
    to.map.box = p.box;
    to.map.density = 1 / p.pattern_size;
    to.map.kind = p.mapping;
    to.mapping_field = p.mapping_field;
    to.project = p.project;
    to.join_blend = p.join_blend;
    to.scale_every = p.scale_every;
    to.progress = progress("bake");
    r.texels = texels(r.atlas, filtered, to);
    r.stats.seconds_texels = clock.lap();

    if (p.solve_seams) {
        clock.lap();
        r.stats.seam_solve = solve_seams(m, r.atlas, r.texels.pages, grid);
        r.stats.seconds_seams = clock.lap();
    }

    clock.lap();
    r.parts = atlas_meshes(m, r.atlas);
    r.stats.utilization = utilization(r.atlas, r.texels.inside_texels);
    std::vector<double> d = texel_density_ratios(m, r.atlas);
    if (!d.empty()) {
        r.stats.density_min = percentile(d, 0);
        r.stats.density_p5 = percentile(d, 5);
        r.stats.density_median = percentile(d, 50);
        r.stats.density_p95 = percentile(d, 95);
        r.stats.density_max = percentile(d, 100);
    }
    r.stats.seams = measure_seams(m, r.atlas, r.texels.pages, grid);
    r.stats.scale = summarize(r.texels.scale);
    r.stats.seconds_quality = clock.lap();
    return r;
}

}   // namespace

BakeResult bake_surface(const Mesh& m, const LevelSet& ls, const Image& pattern, const BakeParams& p, const std::string& source)
{
    const Box grid{ls.field.volume().lo(), ls.field.volume().hi()};   // the caps' rims lie on its faces
    return bake_mesh(
        m, pattern, p, source, [&](const Atlas& a, const Image& img, const TexelBakeOptions& o) { return bake_texels(m, a, ls, img, o); }, &grid);
}

BakeResult bake_patches(const PatchMesh& pm, const std::vector<BezierPatch>& patches, const PatchTopology& topo, const Image& pattern, const BakeParams& p,
                        const std::string& source)
{
    return bake_mesh(
        pm.mesh, pattern, p, source,
        [&](const Atlas& a, const Image& img, const TexelBakeOptions& o) { return bake_patch_texels(pm, patches, topo, a, img, o); }, nullptr);
}

}   // namespace homotex
