// Volumes with known answers, for tests, benchmarks and demos. Each is a grid of n samples per axis
// at 1 mm spacing, origin 0 (world domain [0, n-1] mm on every axis), float values.
#pragma once

#include "core/volume.h"
#include "models/defaults.h"

#include <cstdint>
#include <string>
#include <vector>

namespace homotex::models {

struct VolumeModel {
    Volume volume;
    double iso = 0;   // the iso value of the intended surface
    std::string description;   // one line: what the surface is, with its dimensions
};

// The samples per axis of each volume model unless told (models/defaults.h).
int default_size(const std::string& name);   // by the names make_volume_model takes

// Signed distance to a sphere of radius 0.3 (n-1) centred in the grid, positive inside; iso 0.
// At n = 101: radius 30 in a 100 mm domain (the ball of docs/mapping.md §7).
VolumeModel ball(int n = default_shape_size);
// Signed distance to a torus about z through the centre: major radius 0.25 (n-1), minor 0.1 (n-1).
VolumeModel torus(int n = default_shape_size);
// Union (max) of two tori side by side along x, whose tubes overlap in one region: genus 2.
// Major radius 0.17 (n-1), minor 0.065 (n-1), centres 2R + r apart.
VolumeModel genus2(int n = default_shape_size);
// Electric potential of charges +q at c + a z and -q at c - a z, a = 0.15 (n-1), q = a (so the
// potential is dimensionless), clamped to [-10, 10]; iso 0.5 is the lobe around the positive charge.
VolumeModel dipole(int n = default_shape_size);
// White noise: independent integers 0..255 from a seeded generator (splitmix64), so any integer
// iso equals many voxel values. iso: the median, 127.5 rounded down to 127.
VolumeModel noise(int n = default_noise_size, std::uint64_t seed = default_seed);

// A CT-like head in Hounsfield units, n^3 at 1 mm (default 160): air -1000, soft tissue 40
// (scalp, face, neck), a skull of 1200 HU tables around a 500 HU diploe with a frontal sinus, CSF 8,
// brain 35 with two ventricles, a nasal cavity open to the outside through a nostril, a vertebral
// column of 700 HU whose spinal canal (CSF) runs from the grid's bottom face into the skull; the
// neck is cut by the grid's bottom face. Partial volume (27 points a voxel) and Gaussian noise of
// 12 HU (seeded). iso -500: the skin; 300: the bone.
VolumeModel ct_head(int n = default_ct_head_size, std::uint64_t seed = default_seed);

// A radiotherapy-like dose cloud in Gy, cropped by the grid through the surface of interest: a 60 Gy
// Gaussian (sigma 40, 28, 25 mm) and a 15 Gy boost (sigma 12 mm at (30, -10, 5)), sampled over 198 x
// 158 x 40 mm centred on the origin, n samples along x (2 mm at the default 100). Its 30 Gy surface
// (iso 30) is cut obliquely by the grid's z faces at +-20 mm: the caps and rims of a cropped scan.
VolumeModel dose(int n = default_dose_size);

// The names above, in order, and a lookup by name (false when unknown).
const std::vector<std::string>& volume_model_names();
bool make_volume_model(const std::string& name, int n, std::uint64_t seed, VolumeModel& out);

// Deterministic 64-bit generator used by the models (same numbers on every platform).
struct SplitMix64 {
    std::uint64_t state;
    explicit SplitMix64(std::uint64_t seed) : state(seed) {}
    std::uint64_t next()
    {
        std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }   // [0, 1)
};

}   // namespace homotex::models
