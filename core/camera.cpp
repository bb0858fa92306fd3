#include "core/camera.h"

#include "core/error.h"

#include <cmath>

namespace homotex {

CameraFrame camera_frame(const Camera& c)
{
    CameraFrame f;
    f.eye = c.eye;
    const Vec3 d = c.target - c.eye;
    HOMOTEX_CHECK(d.norm() > 0, "camera eye and target coincide");
    f.forward = d.normalized();
    const Vec3 r = f.forward.cross(c.up);
    HOMOTEX_CHECK(r.norm() > 1e-9 * c.up.norm(), "camera up parallel to the view");
    f.right = r.normalized();
    f.down = f.forward.cross(f.right);
    f.tan_half = std::tan(0.5 * c.yfov_deg * M_PI / 180);
    return f;
}

Camera orbit_camera(const Box& frame, double azimuth_deg, double elevation_deg, const Vec3& up, const Vec3& forward, double yfov_deg)
{
    const Vec3 centre = 0.5 * (frame.lo + frame.hi);
    const double radius = 0.5 * frame.size().norm();
    const Vec3 u = up.normalized();
    const Vec3 a = (forward - forward.dot(u) * u).normalized();   // azimuth 0
    const Vec3 b = u.cross(a);   // azimuth 90
    const double az = azimuth_deg * M_PI / 180, el = elevation_deg * M_PI / 180;
    const Vec3 dir = std::cos(el) * (std::cos(az) * a + std::sin(az) * b) + std::sin(el) * u;
    const double dist = radius / std::sin(0.5 * yfov_deg * M_PI / 180);
    Camera c;
    c.eye = centre + dist * dir;
    c.target = centre;
    // Straight up or down the view is along `up`: the image's up is then the azimuth's far side.
    c.up = std::abs(std::sin(el)) > 1 - 1e-9 ? Vec3(-std::sin(el) * (std::cos(az) * a + std::sin(az) * b)) : u;
    c.yfov_deg = yfov_deg;
    return c;
}

}   // namespace homotex
