// export/: glTF through tinygltf, checked by the Khronos validator and read back.
#include "core/volume_io.h"
#include "export/gltf_writer.h"
#include "core/png.h"
#include "extract/components.h"
#include "extract/marching_cubes.h"
#include "extract/mesh_analysis.h"
#include "models/volumes.h"
#include "test_util.h"

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

using namespace homotex;

namespace {
// Positions and indices of the first primitive, read back with tinygltf.
Mesh read_back(const std::string& file, tinygltf::Model& model)
{
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    REQUIRE(loader.LoadBinaryFromFile(&model, &err, &warn, file));
    CHECK(err.empty());
    CHECK(warn.empty());
    const tinygltf::Primitive& prim = model.meshes.at(0).primitives.at(0);
    auto bytes = [&](int accessor) {
        const tinygltf::Accessor& a = model.accessors[std::size_t(accessor)];
        const tinygltf::BufferView& v = model.bufferViews[std::size_t(a.bufferView)];
        return model.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset;
    };
    Mesh m;
    const tinygltf::Accessor& pa = model.accessors[std::size_t(prim.attributes.at("POSITION"))];
    m.positions.resize(3 * pa.count);
    std::memcpy(m.positions.data(), bytes(prim.attributes.at("POSITION")), 12 * pa.count);
    const tinygltf::Accessor& ia = model.accessors[std::size_t(prim.indices)];
    m.indices.resize(ia.count);
    for (std::size_t i = 0; i < ia.count; ++i)
        m.indices[i] = ia.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? reinterpret_cast<const std::uint16_t*>(bytes(prim.indices))[i]
                                                                                  : reinterpret_cast<const std::uint32_t*>(bytes(prim.indices))[i];
    return m;
}
}  // namespace

TEST_CASE("a ball as .glb: valid, metres, +Y up, outward, and read back as written", "[export]")
{
    test::TempDir dir("glb");
    const models::VolumeModel ball = models::ball(48);
    const Mesh m = marching_cubes(ball.volume, [] {
        MarchingCubesOptions o;
        o.iso = 0;
        return o;
    }());
    for (const bool mirrored : {false, true}) {
        GltfOptions g;
        if (mirrored) g.axes = Vec3(-1, 1, 1).asDiagonal();   // a grid stored right to left
        const std::string file = dir.file(mirrored ? "mirrored.glb" : "ball.glb");
        write_glb(file, m, g);
        test::check_validator_clean(file);
        tinygltf::Model model;
        const Mesh back = read_back(file, model);
        REQUIRE(back.vertex_count() == m.vertex_count());
        REQUIRE(back.triangle_count() == m.triangle_count());
        CHECK(model.asset.generator == "homotex");
        CHECK(model.accessors[0].componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);   // < 65536 vertices
        // Positions: 1e-3 * to_gltf * axes * world.
        const Mat3 R = g.to_gltf * g.axes;
        double worst = 0;
        for (std::size_t i = 0; i < m.vertex_count(); ++i) {
            const Vec3 want = 1e-3 * (R * Vec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]));
            worst = std::max(worst, (want - Vec3(back.positions[3 * i], back.positions[3 * i + 1], back.positions[3 * i + 2])).norm());
        }
        CHECK(worst < 1e-7);
        // Still outward after the mirror: the enclosed volume is positive, 4/3 pi r^3 in m^3.
        const MeshAnalysis a = analyze_mesh(back);
        CHECK(a.closed_manifold());
        const double r = 0.3 * 47e-3;
        CHECK(a.volume == Approx(4.0 / 3 * M_PI * r * r * r).epsilon(0.01));
    }
    CHECK(dir.count() == 2);
    CHECK_THROWS_WITH(write_glb(dir.file("x.gltf"), m, GltfOptions{}), dir.file("x.gltf") + ": glTF output must end in .glb");
}

TEST_CASE("the MRI head as .glb: valid, upright and life-sized", "[export][mri]")
{
    test::TempDir dir("headglb");
    const Volume v = read_volume(std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz");
    MarchingCubesOptions o;
    o.iso = 35;
    const Mesh skin = filter_components(marching_cubes(v, o), parse_keep("largest"));
    GltfOptions g;
    g.axes = v.axes;
    g.metres_per_unit = metres_per_unit(v.units);
    write_glb(dir.file("head.glb"), skin, g);
    test::check_validator_clean(dir.file("head.glb"));
    tinygltf::Model model;
    const Mesh back = read_back(dir.file("head.glb"), model);
    CHECK(model.accessors[0].componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    const auto& mn = model.accessors[1].minValues;
    const auto& mx = model.accessors[1].maxValues;
    // Life-sized in metres: about 0.15 m wide (x), 0.18 m from the neck cut to the crown (y, up),
    // 0.21 m front to back (z); the head's top is +Y.
    CHECK(mx[0] - mn[0] == Approx(0.16).margin(0.03));
    CHECK(mx[1] - mn[1] == Approx(0.18).margin(0.03));
    CHECK(mx[2] - mn[2] == Approx(0.21).margin(0.03));
    CHECK(analyze_mesh(back).volume > 0);
}

