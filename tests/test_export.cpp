// export/: glTF through tinygltf, checked by the Khronos validator and read back.
#include "core/volume_io.h"
#include "core/error.h"
#include "export/gltf_reader.h"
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
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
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
}   // namespace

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

TEST_CASE("glTF reader: sizes, offsets, strides, node graphs and URIs from the file are checked before use", "[export]")
{
    test::TempDir dir("gltf_bad");
    // One triangle: three float positions (36 bytes) then three unsigned short indices (6 bytes),
    // in a base64 data URI.
    std::string bin(44, '\0');
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::uint16_t idx[3] = {0, 1, 2};
    std::memcpy(bin.data(), pos, 36);
    std::memcpy(bin.data() + 36, idx, 6);
    static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string enc;
    for (std::size_t i = 0; i < bin.size(); i += 3) {
        const std::uint32_t v = std::uint32_t(std::uint8_t(bin[i])) << 16 | (i + 1 < bin.size() ? std::uint32_t(std::uint8_t(bin[i + 1])) << 8 : 0) |
            (i + 2 < bin.size() ? std::uint32_t(std::uint8_t(bin[i + 2])) : 0);
        enc += b64[v >> 18 & 63];
        enc += b64[v >> 12 & 63];
        enc += i + 1 < bin.size() ? b64[v >> 6 & 63] : '=';
        enc += i + 2 < bin.size() ? b64[v & 63] : '=';
    }
    auto gltf = [&](const std::string& pos_accessor, const std::string& pos_view, const std::string& nodes, const std::string& scene_nodes) {
        return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":)" + scene_nodes + R"(}],"nodes":)" + nodes +
            R"(,"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],"accessors":[)" + pos_accessor +
            R"(,{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],"bufferViews":[)" + pos_view +
            R"(,{"buffer":0,"byteOffset":36,"byteLength":6}],"buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)" + enc + R"("}]})";
    };
    const std::string acc = R"({"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]})";
    const std::string view = R"({"buffer":0,"byteLength":36})";
    const std::string one_node = R"([{"mesh":0}])";
    auto write = [&](const std::string& name, const std::string& text) {
        std::ofstream(dir.file(name)) << text;
        return dir.file(name);
    };
    // The file is refused with one line that names it and says `says`.
    auto refuses = [](const std::string& file, const std::string& says) {
        try {
            read_gltf(file);
            FAIL("no error");
        } catch (const InputError& e) {
            const std::string m = e.what();
            INFO(m);
            CHECK(m.rfind(file + ": ", 0) == 0);
            CHECK(m.find(says) != std::string::npos);
            CHECK(m.find('\n') == std::string::npos);
        } catch (const std::exception& e) {
            FAIL(std::string("not an InputError: ") + e.what());
        }
    };
    const GltfScene good = read_gltf(write("good.gltf", gltf(acc, view, one_node, "[0]")));
    REQUIRE(good.asset.parts.size() == 1);
    CHECK(good.asset.parts[0].triangle_count() == 1);
    const struct {
        std::string name, text, says;
    } cases[] = {
        // A count whose size wraps 2^64 (x 12 bytes), past the reader's limit.
        {"count.gltf", gltf(R"({"bufferView":0,"componentType":5126,"count":1537228672809129302,"type":"VEC3"})", view, one_node, "[0]"),
         "POSITION: count 1537228672809129302 is past what homotex reads"},
        {"long.gltf", gltf(R"({"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"})", view, one_node, "[0]"),
         "POSITION reaches past the end of its bufferView"},
        // An accessor offset near 2^64: start + length would wrap.
        {"offset.gltf", gltf(R"({"bufferView":0,"byteOffset":18446744073709551600,"componentType":5126,"count":3,"type":"VEC3"})", view, one_node, "[0]"),
         "POSITION reaches past the end of its bufferView"},
        // A view past its buffer's byteLength: refused before tinygltf reads it (an image's view
        // would reach the image decoder unchecked: found by tests/fuzz/fuzz_gltf).
        {"view.gltf", gltf(acc, R"({"buffer":0,"byteOffset":40,"byteLength":36})", one_node, "[0]"),
         "bufferView 0 reaches past the end of buffer 0 (offset 40 + length 36 > 44 bytes)"},
        {"image_view.gltf",
         gltf(acc, R"({"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":30,"byteLength":1827})", one_node, "[0]")
             .insert(1, R"("images":[{"bufferView":1,"mimeType":"image/png"}],)"),
         "bufferView 1 reaches past the end of buffer 0 (offset 30 + length 1827 > 44 bytes)"},
        // (tinygltf reads a negative stride as none, and refuses one under 4 itself.)
        {"stride.gltf", gltf(acc, R"({"buffer":0,"byteLength":36,"byteStride":-4})", one_node, "[0]"),
         "bufferView 0: byteStride -4 (glTF: a multiple of 4 from 4 to 252)"},
        {"stride6.gltf", gltf(acc, R"({"buffer":0,"byteLength":36,"byteStride":6})", one_node, "[0]"), "cannot read glTF: Invalid `byteStride' value"},
        // A node graph that reuses nodes (children [1, 1]): glTF's nodes are strict trees.
        {"dag.gltf", gltf(acc, view, R"([{"children":[1,1]},{"mesh":0}])", "[0]"), "has a node tree that is not a tree (node 1 is reached twice)"},
        {"cycle.gltf", gltf(acc, view, R"([{"children":[1]},{"children":[0],"mesh":0}])", "[0]"),
         "has a node tree that is not a tree (node 0 is reached twice)"},
        // Binary files too short for the header, or not glTF at all (found by tests/fuzz/fuzz_gltf:
        // tinygltf indexed the empty file and threw std::out_of_range).
        {"empty.glb", "", "is too short for binary glTF (0 bytes;"},
        {"short.glb", "glTF\x02\x01\x01\x01\x01\x01", "is too short for binary glTF (10 bytes;"},
        {"text.glb", "this is not a binary glTF file at all", "is not binary glTF (its first 4 bytes are not 'glTF')"},
    };
    // External buffers: beside the asset it reads; out of its folder (plain or percent-encoded
    // "../") or absolute it refuses by name.
    std::filesystem::create_directory(dir.path / "sub");
    std::ofstream(dir.file("outside.bin"), std::ios::binary) << bin;
    std::ofstream(dir.file("sub/inside.bin"), std::ios::binary) << bin;
    const std::string data_uri = "data:application/octet-stream;base64," + enc;
    auto external = [&](const std::string& uri) {
        std::string t = gltf(acc, view, one_node, "[0]");
        t.replace(t.find(data_uri), data_uri.size(), uri);
        return t;
    };
    CHECK(read_gltf(write("sub/inside.gltf", external("inside.bin"))).asset.parts[0].triangle_count() == 1);
    for (const auto& [name, uri, says] : std::vector<std::array<std::string, 3>>{
             {"sub/up.gltf", "../outside.bin", "leads outside the asset's folder"},
             {"sub/up_encoded.gltf", "..%2Foutside.bin", "leads outside the asset's folder"},
             {"sub/absolute.gltf", dir.file("outside.bin"), "buffers 0: the URI " + dir.file("outside.bin") + " is absolute"},
             {"sub/scheme.gltf", "file:///etc/hostname", "is absolute"}}) {
        INFO(name);
        refuses(write(name, external(uri)), says);
    }
    for (const auto& c : cases) {
        INFO(c.name);
        refuses(write(c.name, c.text), c.says);
    }
    // Required extensions: one it does not read is named and refused (meshopt, quantization); one
    // that changes only the shading (unlit) is drawn.
    auto requiring = [&](const std::string& ext) {
        std::string t = gltf(acc, view, one_node, "[0]");
        t.insert(1, R"("extensionsUsed":[")" + ext + R"("],"extensionsRequired":[")" + ext + R"("],)");
        return t;
    };
    for (const char* ext : {"EXT_meshopt_compression", "KHR_mesh_quantization", "KHR_draco_mesh_compression"})
        refuses(write(std::string(ext) + ".gltf", requiring(ext)), std::string("requires the glTF extension ") + ext + ", which this reader does not support");
    CHECK(read_gltf(write("unlit.gltf", requiring("KHR_materials_unlit"))).asset.parts[0].triangle_count() == 1);
}
