// The view options `raycast` and `render` share with `bake --camera`: an explicit camera, or an
// azimuth and elevation around the surface.
#pragma once

#include "core/camera.h"

#include <CLI/CLI.hpp>

#include <string>

namespace homotex::cli {

// "eye=x,y,z:target=x,y,z[:up=x,y,z][:fov=deg]" (up +z and fov 45 unless given), world units.
// Throws InputError naming --camera.
Camera parse_camera(const std::string& s);

// --samples' default for raycast and render alike: 2 x 2 rays or sub-pixels a pixel, so that the
// two commands' images are antialiased the same way and `compare` measures the mapping, not the
// edges (the libraries' own default, 1, is the bare image the tests reason about).
inline constexpr int default_view_samples = 2;

struct ViewArgs {
    std::string camera, view, size = "512x512";
    double fov = default_orbit_yfov_deg;

    void add_options(CLI::App* app);
    bool given() const { return !camera.empty() || !view.empty(); }
    // The camera: --camera as given, else --view's azimuth,elevation (default 0,0) around `frame`
    // with the world's `up` and `forward` axes (orbit_camera).
    Camera resolve(const Box& frame, const Vec3& up, const Vec3& forward) const;
    // --size as width and height, each 1 .. 16384. Throws InputError naming --size.
    std::array<int, 2> image_size() const;
};

}   // namespace homotex::cli
