// homotex probe VOLUME --iso V --pattern-size L [--box ...] [--mapping ...] < points
#include "cli/commands.h"
#include "core/error.h"
#include "core/mapping.h"
#include "core/surface_box.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <sstream>

namespace homotex::cli {

namespace {
struct ProbeArgs {
    VolumeInput in;
    double iso = 0, size = 0, eps = MappingParams{}.eps;
    std::string box, mapping = "homotopy", inside = "greater";
};

using Json = nlohmann::ordered_json;   // keys in the documented order
Json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Json vec(const Vec2& v) { return {v.x(), v.y()}; }
}   // namespace

void add_probe(CLI::App& app)
{
    auto a = std::make_shared<ProbeArgs>();
    CLI::App* sub = app.add_subcommand("probe", "Map points read from stdin (\"x y z\" in world units, one a line) and print one JSON object a line");
    a->in.add_options(sub);
    sub->add_option("--iso", a->iso, "Iso value of the surface")->required();
    sub->add_option("--pattern-size", a->size, "World units per pattern instance (density = 1/L)")->required();
    sub->add_option("--box", a->box, "Mapping box x0,y0,z0,x1,y1,z1 in world units (default: the level set's bounds grown by one voxel)");
    sub->add_option("--mapping", a->mapping, "homotopy, envmap or triplanar")->capture_default_str();
    sub->add_option("--inside", a->inside, "Which side is the object: greater ({f >= iso}) or less")->capture_default_str();
    sub->add_option("--eps", a->eps, "Jacobian clamp (docs/mapping.md §4)")->capture_default_str();
    sub->callback([a] {
        if (!(a->size > 0)) throw InputError("--pattern-size", "must be positive, got " + std::to_string(a->size));
        if (!(a->eps > 0)) throw InputError("--eps", "must be positive");
        const Inside inside = parse_inside(a->inside);
        MappingParams p;
        p.kind = parse_mapping(a->mapping);
        p.density = 1.0 / a->size;
        p.eps = a->eps;
        const Volume v = a->in.read();
        const VolumeStats st = volume_stats(v, {});
        check_iso_in_range(a->in.path, a->iso, st);
        const Field f(v);
        const LevelSet ls{f, a->iso, inside};
        if (!a->box.empty()) {
            const auto b = parse_list(a->box, 6, "--box");
            p.box.lo = Vec3(b[0], b[1], b[2]);
            p.box.hi = Vec3(b[3], b[4], b[5]);
            if (!((p.box.hi.array() > p.box.lo.array()).all())) throw InputError("--box", "needs x1 > x0, y1 > y0 and z1 > z0");
        } else {
            p.box = surface_box(ls, a->in.path).box;
            std::fprintf(stderr, "box %g,%g,%g,%g,%g,%g (level-set bounds grown by one voxel)\n", p.box.lo.x(), p.box.lo.y(), p.box.lo.z(), p.box.hi.x(),
                         p.box.hi.y(), p.box.hi.z());
        }

        // Points may start far from the surface: allow the walk to cross the whole grid (400
        // steps, 20 times the default's, and as far as the grid's diagonal).
        ProjectOptions po;
        po.max_steps = 20 * ProjectOptions{}.max_steps;
        po.max_distance = (v.hi() - v.lo()).norm();
        std::string line;
        long lineno = 0;
        while (std::getline(std::cin, line)) {
            ++lineno;
            if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
            std::istringstream ls_in(line);
            double x, y, z;
            std::string rest;
            if (!(ls_in >> x >> y >> z) || (ls_in >> rest))
                throw InputError("stdin line " + std::to_string(lineno), "expected three numbers \"x y z\", got '" + line + "'");
            Json j;
            const Vec3 X(x, y, z);
            const std::optional<SurfaceFrame> fr = ls.frame_near(X, po);
            if (!fr) {
                j["in"] = vec(X);
                j["error"] = "no surface point found from here (the gradient vanishes or the projection did not converge)";
            } else if (!p.box.contains(fr->P)) {
                j["in"] = vec(X);
                j["p"] = vec(fr->P);
                j["error"] = "the surface point is outside the box";
            } else {
                const MapResult m = map_frame(*fr, p);
                j["p"] = vec(fr->P);
                j["n"] = vec(fr->N);
                j["wall"] = wall_name(m.hit);
                j["w"] = vec(m.hit.w);
                j["S"] = vec(m.S);
                j["uv"] = vec(m.uv);
                if (m.clamped) j["clamped"] = true;
            }
            std::cout << j.dump() << '\n';
        }
    });
}

}   // namespace homotex::cli
