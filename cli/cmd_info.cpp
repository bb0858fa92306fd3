// homotex info VOLUME
#include "cli/commands.h"

#include <cstdio>

namespace homotex::cli {

void add_info(CLI::App& app)
{
    auto in = std::make_shared<VolumeInput>();
    CLI::App* sub = app.add_subcommand("info", "Print a volume's dims, spacing, units, value range, percentiles and a suggested iso value");
    in->add_options(sub);
    sub->callback([in] {
        const Volume v = in->read();
        const VolumeStats s = volume_stats(v);
        const Vec3 hi = v.hi();
        std::printf("file         %s\n", in->path.c_str());
        std::printf("format       %s\n", v.format.c_str());
        std::printf("dims         %d x %d x %d (%zu voxels)\n", v.nx, v.ny, v.nz, v.size());
        std::printf("spacing      %g x %g x %g %s\n", v.spacing.x(), v.spacing.y(), v.spacing.z(), v.units.c_str());
        std::printf("extent       (%g, %g, %g) - (%g, %g, %g) %s\n", v.origin.x(), v.origin.y(), v.origin.z(), hi.x(), hi.y(), hi.z(), v.units.c_str());
        std::printf("axes         i (%.3g %.3g %.3g)  j (%.3g %.3g %.3g)  k (%.3g %.3g %.3g) in scanner space\n", v.axes(0, 0), v.axes(1, 0), v.axes(2, 0),
                    v.axes(0, 1), v.axes(1, 1), v.axes(2, 1), v.axes(0, 2), v.axes(1, 2), v.axes(2, 2));
        std::printf("orientation  %s\n", v.orientation.c_str());
        std::printf("range        %g .. %g, mean %g\n", double(s.min), double(s.max), s.mean);
        std::printf("percentiles ");
        for (auto& [p, val] : s.percentiles) std::printf(" p%g=%g", p, double(val));
        std::printf("\n");
        std::printf("otsu          %g (threshold between the two main classes of values)\n", double(s.otsu));
        std::printf("suggested iso %g (%s)\n", double(s.suggested_iso), describe(s.suggested_by));
        if (!s.caution.empty()) std::fprintf(stderr, "homotex: warning: %s: %s\n", in->path.c_str(), s.caution.c_str());
    });
}

}   // namespace homotex::cli
