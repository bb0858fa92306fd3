#include "export/gltf_writer.h"

#include "core/error.h"
#include "core/file_util.h"

#include <tiny_gltf.h>

#include <cstring>
#include <limits>

namespace homotex {

double metres_per_unit(const std::string& units)
{
    if (units == "m") return 1.0;
    if (units == "um") return 1e-6;
    return 1e-3;   // mm, and files that do not say (medical volumes are mm)
}

namespace {
template <class T>
void append(std::vector<unsigned char>& buf, const T* data, std::size_t count)
{
    const std::size_t at = buf.size();
    buf.resize(at + count * sizeof(T));
    std::memcpy(buf.data() + at, data, count * sizeof(T));
    while (buf.size() % 4) buf.push_back(0);
}

int add_view(tinygltf::Model& model, std::size_t offset, std::size_t length, int target)
{
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = offset;
    v.byteLength = length;
    v.target = target;
    model.bufferViews.push_back(v);
    return int(model.bufferViews.size() - 1);
}
}  // namespace

void write_glb(const std::string& path, const Mesh& m, const GltfOptions& opt)
{
    if (!ends_with_ci(path, ".glb")) throw InputError(path, "glTF output must end in .glb");
    if (m.triangle_count() == 0) throw InputError(path, "refusing to write an empty mesh");
    const Mat3 R = opt.to_gltf * opt.axes;
    const bool mirror = R.determinant() < 0;
    const Mat3 Nmat = R.inverse().transpose();

    const std::size_t nv = m.vertex_count();
    std::vector<float> pos(3 * nv), nrm;
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
    for (std::size_t i = 0; i < nv; ++i) {
        const Vec3 p = opt.metres_per_unit * (R * Vec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]));
        for (int k = 0; k < 3; ++k) {
            pos[3 * i + std::size_t(k)] = float(p[k]);
            lo[k] = std::min(lo[k], float(p[k]));
            hi[k] = std::max(hi[k], float(p[k]));
        }
    }
    if (m.normals.size() == 3 * nv) {
        nrm.resize(3 * nv);
        for (std::size_t i = 0; i < nv; ++i) {
            Vec3 n = Nmat * Vec3(m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]);
            n.normalize();
            for (int k = 0; k < 3; ++k) nrm[3 * i + std::size_t(k)] = float(n[k]);
        }
    }

    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = opt.generator;
    model.buffers.resize(1);
    std::vector<unsigned char>& buf = model.buffers[0].data;

    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    // Indices, flipped per triangle when the transform mirrors.
    const bool small = nv <= 65535;
    {
        const std::size_t at = buf.size();
        const std::size_t n = m.indices.size();
        if (small) {
            std::vector<std::uint16_t> idx(n);
            for (std::size_t t = 0; t < n / 3; ++t)
                for (int k = 0; k < 3; ++k) idx[3 * t + std::size_t(k)] = std::uint16_t(m.indices[3 * t + std::size_t(mirror && k ? 3 - k : k)]);
            append(buf, idx.data(), n);
        } else {
            std::vector<std::uint32_t> idx(n);
            for (std::size_t t = 0; t < n / 3; ++t)
                for (int k = 0; k < 3; ++k) idx[3 * t + std::size_t(k)] = m.indices[3 * t + std::size_t(mirror && k ? 3 - k : k)];
            append(buf, idx.data(), n);
        }
        tinygltf::Accessor a;
        a.bufferView = add_view(model, at, n * (small ? 2 : 4), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        a.componentType = small ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        a.count = n;
        a.type = TINYGLTF_TYPE_SCALAR;
        model.accessors.push_back(a);
        prim.indices = int(model.accessors.size() - 1);
    }
    // A float VEC3 vertex attribute (POSITION carries min and max, as glTF requires).
    auto add_vec3 = [&](const std::vector<float>& data, bool bounds) {
        const std::size_t at = buf.size();
        append(buf, data.data(), data.size());
        tinygltf::Accessor a;
        a.bufferView = add_view(model, at, data.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.count = nv;
        a.type = TINYGLTF_TYPE_VEC3;
        if (bounds) {
            a.minValues = {lo[0], lo[1], lo[2]};
            a.maxValues = {hi[0], hi[1], hi[2]};
        }
        model.accessors.push_back(a);
        return int(model.accessors.size() - 1);
    };
    prim.attributes["POSITION"] = add_vec3(pos, true);
    if (!nrm.empty()) prim.attributes["NORMAL"] = add_vec3(nrm, false);
    tinygltf::Material mat;
    mat.name = "surface";
    mat.pbrMetallicRoughness.baseColorFactor = {0.8, 0.8, 0.8, 1.0};
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = 1.0;
    model.materials.push_back(mat);
    prim.material = 0;
    tinygltf::Mesh mesh;
    mesh.name = "surface";
    mesh.primitives.push_back(prim);
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.mesh = 0;
    node.name = "surface";
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    write_atomically(path, [&](const std::string& tmp) {
        tinygltf::TinyGLTF gltf;
        if (!gltf.WriteGltfSceneToFile(&model, tmp, true, true, false, true)) throw InputError(path, "cannot write glTF");
    });
}

}  // namespace homotex
