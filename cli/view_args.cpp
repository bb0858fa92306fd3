#include "cli/view_args.h"

#include "cli/commands.h"
#include "core/error.h"

#include <cmath>
#include <sstream>

namespace homotex::cli {

Camera parse_camera(const std::string& s)
{
    Camera c;   // (its field of view unless fov= is given)
    bool eye = false, target = false;
    std::stringstream ss(s);
    std::string part;
    while (std::getline(ss, part, ':')) {
        const std::size_t eq = part.find('=');
        if (eq == std::string::npos) throw InputError("--camera", "'" + part + "' is not key=value (keys: eye, target, up, fov)");
        const std::string key = part.substr(0, eq), val = part.substr(eq + 1);
        if (key == "fov") {
            const std::vector<double> f = parse_list(val, 1, "--camera fov");
            if (!(f[0] > 0 && f[0] < 180)) throw InputError("--camera", "fov must be in (0, 180) degrees");
            c.yfov_deg = f[0];
            continue;
        }
        const std::vector<double> v = parse_list(val, 3, "--camera " + key);
        const Vec3 p(v[0], v[1], v[2]);
        if (key == "eye")
            c.eye = p, eye = true;
        else if (key == "target")
            c.target = p, target = true;
        else if (key == "up")
            c.up = p;
        else
            throw InputError("--camera", "unknown key '" + key + "' (keys: eye, target, up, fov)");
    }
    if (!eye || !target) throw InputError("--camera", "needs eye=x,y,z and target=x,y,z");
    const Vec3 d = c.eye - c.target;
    if (!(d.norm() > 0)) throw InputError("--camera", "eye and target coincide");
    if (!(d.normalized().cross(c.up).norm() > 1e-6 * c.up.norm())) throw InputError("--camera", "up must not be parallel to the view direction");
    return c;
}

void ViewArgs::add_options(CLI::App* app)
{
    auto* cam = app->add_option("--camera", camera, "eye=x,y,z:target=x,y,z[:up=x,y,z][:fov=deg], world units (as bake --camera)");
    app->add_option("--view", view, "AZIMUTH,ELEVATION in degrees around the surface (0,0: from the front, +y for a scanner volume)")->excludes(cam);
    app->add_option("--fov", fov, "Vertical field of view for --view, degrees")->capture_default_str();
    app->add_option("--size", size, "Image size WxH")->capture_default_str();
}

Camera ViewArgs::resolve(const Box& frame, const Vec3& up, const Vec3& forward) const
{
    if (!camera.empty()) return parse_camera(camera);
    if (!(fov > 0 && fov < 180)) throw InputError("--fov", "must be in (0, 180) degrees");
    double az = 0, el = 0;
    if (!view.empty()) {
        const std::vector<double> v = parse_list(view, 2, "--view");
        if (!(std::abs(v[1]) <= 90)) throw InputError("--view", "elevation must be in -90 .. 90 degrees");
        az = v[0], el = v[1];
    }
    return orbit_camera(frame, az, el, up, forward, fov);
}

std::array<int, 2> ViewArgs::image_size() const
{
    const std::vector<double> v = parse_list(size, 2, "--size");
    for (double d : v)
        if (!(d >= 1 && d <= 16384 && d == std::floor(d)))
            throw InputError("--size", "width and height must be whole numbers in 1 .. 16384, got '" + size + "'");
    return {int(v[0]), int(v[1])};
}

}   // namespace homotex::cli
