// A pinhole camera in world units (the volume's frame), shared by `bake --camera` (stored in the
// .glb), `raycast` and `render`, so one view can be drawn three ways.
#pragma once

#include "core/box.h"

#include <cmath>

namespace homotex {

struct Camera {
    Vec3 eye = Vec3::Zero(), target = Vec3::UnitX(), up = Vec3::UnitZ();
    double yfov_deg = 45;   // vertical field of view
};

// The camera's orthonormal frame: `forward` from eye to target, `right` and `down` spanning the
// image plane (x to the right, y down, as image rows run). Requires up not parallel to forward.
struct CameraFrame {
    Vec3 eye = Vec3::Zero(), forward = Vec3::UnitX(), right = Vec3::UnitY(), down = -Vec3::UnitZ();
    double tan_half = 0.41;   // tan(yfov / 2)
};
CameraFrame camera_frame(const Camera& c);

// The field of view of the views around a box unless told (degrees; --fov of raycast and render).
inline constexpr double default_orbit_yfov_deg = 30;

// The view from azimuth and elevation (degrees) around a box: the target is the box's centre, the
// eye on the sphere that frames the box's bounding sphere at the given field of view, `up` the
// world axis that is up (azimuth 0 looks along -forward_axis, i.e. from +forward_axis, and turns
// counter-clockwise seen from above; elevation 90 looks down). For a RAS+ head (up +z, forward +y)
// azimuth 0 is the face.
Camera orbit_camera(const Box& frame, double azimuth_deg, double elevation_deg, const Vec3& up = Vec3::UnitZ(), const Vec3& forward = Vec3::UnitY(),
                    double yfov_deg = default_orbit_yfov_deg);

// The primary ray through image point (x, y) in pixels (0,0 the top-left corner of the top-left
// pixel) of a width x height image: unit direction from the eye. Square pixels.
inline Vec3 ray_direction(const CameraFrame& f, int width, int height, double x, double y)
{
    const double s = 2 * f.tan_half / height;
    return (f.forward + (x - 0.5 * width) * s * f.right + (y - 0.5 * height) * s * f.down).normalized();
}

// World units one pixel spans at the target's distance, seen square on: what a pattern is
// prefiltered for before it is drawn into an image of that height.
inline double pixel_footprint(const Camera& c, int height) { return 2 * std::tan(0.5 * c.yfov_deg * M_PI / 180) * (c.target - c.eye).norm() / height; }

}   // namespace homotex
