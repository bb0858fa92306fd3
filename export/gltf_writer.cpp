#include "export/gltf_writer.h"

#include "core/error.h"
#include "core/file_util.h"
#include "core/jpeg.h"
#include "core/png.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <oneapi/tbb/parallel_for.h>

#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <unistd.h>

namespace homotex {

Mat3 up_rotation(const std::string& up, const std::string& what)
{
    if (up.size() != 2 || (up[0] != '+' && up[0] != '-') || up[1] < 'x' || up[1] > 'z')
        throw InputError(what, "'" + up + "' is not an axis (use +x, -x, +y, -y, +z or -z)");
    const int axis = up[1] - 'x';
    const Vec3 u = (up[0] == '+' ? 1.0 : -1.0) * Vec3::Unit(axis);
    const Vec3 f = axis == 2 ? Vec3::UnitY() : Vec3::UnitZ();
    Mat3 R;
    R.row(0) = u.cross(f).transpose();
    R.row(1) = u.transpose();
    R.row(2) = f.transpose();
    return R;
}

namespace {

template <class T>
std::size_t append(std::vector<unsigned char>& buf, const T* data, std::size_t count)
{
    const std::size_t at = buf.size();
    buf.resize(at + count * sizeof(T));
    std::memcpy(buf.data() + at, data, count * sizeof(T));
    while (buf.size() % 4) buf.push_back(0);
    return at;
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

int add_accessor(tinygltf::Model& model, int view, int component, int type, std::size_t count)
{
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = component;
    a.type = type;
    a.count = count;
    model.accessors.push_back(a);
    return int(model.accessors.size() - 1);
}

tinygltf::Value to_value(const nlohmann::json& j)
{
    switch (j.type()) {
    case nlohmann::json::value_t::boolean: return tinygltf::Value(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return tinygltf::Value(j.get<int>());
    case nlohmann::json::value_t::number_float: return tinygltf::Value(j.get<double>());
    case nlohmann::json::value_t::string: return tinygltf::Value(j.get<std::string>());
    case nlohmann::json::value_t::array: {
        tinygltf::Value::Array a;
        for (const auto& e : j) a.push_back(to_value(e));
        return tinygltf::Value(std::move(a));
    }
    case nlohmann::json::value_t::object: {
        tinygltf::Value::Object o;
        for (const auto& [k, v] : j.items()) o[k] = to_value(v);
        return tinygltf::Value(std::move(o));
    }
    default: return tinygltf::Value();
    }
}

// The image encoded as PNG or JPEG (JPEG drops alpha): PNG by encode_png (zlib level 1, 2% larger
// than 6 on the head's atlas and faster; the bands deflated on all threads: the head's page 0.5 s
// faster than through OpenImageIO's libpng, the same pixels), JPEG by libjpeg-turbo at quality 98.
std::vector<unsigned char> encode(const Image& img, bool jpeg) { return jpeg ? encode_jpeg(img) : encode_png(img, 1); }

// A file name as a URI reference (RFC 3986): every byte but the unreserved ones percent-encoded,
// so that "%", "#", "?", "+" and spaces in an output's name survive a reader's decoding.
std::string uri_of(const std::string& name)
{
    static const char* hex = "0123456789ABCDEF";
    std::string u;
    for (const unsigned char c : name) {
        if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~')
            u += char(c);
        else
            u += '%', u += hex[c >> 4], u += hex[c & 15];
    }
    return u;
}

// Writes bytes to path through a temporary name.
void write_bytes(const std::string& path, const unsigned char* data, std::size_t size)
{
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream f(tmp, std::ios::binary);
        f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
        if (!f) throw InputError(tmp, "cannot write");
    });
}

bool no_image_writer(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) { return false; }

// A part's primitive: its indices (flipped per triangle when R mirrors), positions (in glTF's
// frame and metres, with their bounds), normals and texture coordinates, appended to the buffer.
tinygltf::Primitive add_geometry(tinygltf::Model& model, const Mesh& m, const Mat3& R, const GltfOptions& opt, bool textured)
{
    std::vector<unsigned char>& buf = model.buffers[0].data;
    const bool mirror = R.determinant() < 0;
    const Mat3 Nmat = R.inverse().transpose();
    const std::size_t nv = m.vertex_count();
    std::vector<float> pos(3 * nv), nrm;
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
    for (std::size_t i = 0; i < nv; ++i) {
        const Vec3 p = opt.metres_per_unit * (R * (mesh_vertex(m, std::uint32_t(i)) - opt.origin));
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
            n = n.norm() > 0 ? n.normalized() : Vec3::UnitY();
            for (int k = 0; k < 3; ++k) nrm[3 * i + std::size_t(k)] = float(n[k]);
        }
    }
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    // Indices, flipped per triangle when the transform mirrors.
    const std::size_t n = m.indices.size();
    const bool small = nv <= 65535;
    std::size_t at;
    if (small) {
        std::vector<std::uint16_t> idx(n);
        for (std::size_t t = 0; t < n / 3; ++t)
            for (int k = 0; k < 3; ++k) idx[3 * t + std::size_t(k)] = std::uint16_t(m.indices[3 * t + std::size_t(mirror && k ? 3 - k : k)]);
        at = append(buf, idx.data(), n);
    } else {
        std::vector<std::uint32_t> idx(n);
        for (std::size_t t = 0; t < n / 3; ++t)
            for (int k = 0; k < 3; ++k) idx[3 * t + std::size_t(k)] = m.indices[3 * t + std::size_t(mirror && k ? 3 - k : k)];
        at = append(buf, idx.data(), n);
    }
    prim.indices = add_accessor(model, add_view(model, at, n * (small ? 2 : 4), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                small ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, n);
    auto add_attr = [&](const std::vector<float>& data, int type, int comps) {
        const std::size_t off = append(buf, data.data(), data.size());
        return add_accessor(model, add_view(model, off, data.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, type,
                            data.size() / std::size_t(comps));
    };
    prim.attributes["POSITION"] = add_attr(pos, TINYGLTF_TYPE_VEC3, 3);
    model.accessors.back().minValues = {lo[0], lo[1], lo[2]};
    model.accessors.back().maxValues = {hi[0], hi[1], hi[2]};
    if (!nrm.empty()) prim.attributes["NORMAL"] = add_attr(nrm, TINYGLTF_TYPE_VEC3, 3);
    if (textured && m.uvs.size() == 2 * nv) prim.attributes["TEXCOORD_0"] = add_attr(m.uvs, TINYGLTF_TYPE_VEC2, 2);

    return prim;
}

// A part's material: its atlas page as the base colour (the image in the buffer for .glb, else a
// file beside the .gltf, named from the output's stem), or a grey. Returns the material's index;
// a textured part's index is recorded in image_part.
int add_material(tinygltf::Model& model, std::size_t pi, const GltfOptions& opt, bool textured, bool binary, const std::string& stem,
                 const std::vector<unsigned char>& encoded, std::vector<std::size_t>& image_part)
{
    std::vector<unsigned char>& buf = model.buffers[0].data;
    tinygltf::Material mat;
    mat.name = textured ? opt.name + " atlas " + std::to_string(pi) : opt.name;
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = 1.0;
    mat.doubleSided = opt.double_sided;
    if (textured) {
        mat.pbrMetallicRoughness.baseColorTexture.index = int(model.textures.size());
        tinygltf::Texture tex;
        tex.sampler = 0;
        tex.source = int(model.images.size());
        model.textures.push_back(tex);
        tinygltf::Image im;
        im.name = stem + "_" + std::to_string(pi);
        im.mimeType = opt.jpeg ? "image/jpeg" : "image/png";
        if (binary) {
            const std::vector<unsigned char>& bytes = encoded;
            im.bufferView = add_view(model, append(buf, bytes.data(), bytes.size()), bytes.size(), 0);
            model.bufferViews.back().target = 0;
        } else {
            im.uri = uri_of(im.name + (opt.jpeg ? ".jpg" : ".png"));
        }
        model.images.push_back(im);
        image_part.push_back(pi);
    } else {
        mat.pbrMetallicRoughness.baseColorFactor = {0.8, 0.8, 0.8, 1.0};
    }
    if (opt.unlit) mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
    model.materials.push_back(mat);
    return int(model.materials.size() - 1);
}

// The camera of --camera as a node looking from eye to target, in glTF's frame and metres.
void add_camera(tinygltf::Model& model, tinygltf::Scene& scene, const Mat3& R, const GltfOptions& opt)
{
    const Camera& c = *opt.camera;
    const Vec3 eye = opt.metres_per_unit * (R * (c.eye - opt.origin)), target = opt.metres_per_unit * (R * (c.target - opt.origin));
    const Vec3 up = R * c.up;
    const Vec3 z = (eye - target).normalized();
    const Vec3 x = up.cross(z).normalized();
    if (!(x.norm() > 0.5)) throw InputError("--camera", "up must not be parallel to the view direction");
    Mat3 M;
    M.col(0) = x;
    M.col(1) = z.cross(x);
    M.col(2) = z;
    const Eigen::Quaterniond q(M);
    tinygltf::Camera cam;
    cam.type = "perspective";
    cam.name = "view";
    cam.perspective.yfov = c.yfov_deg * M_PI / 180;
    cam.perspective.znear = std::max(1e-4, 0.01 * (eye - target).norm());
    cam.perspective.zfar = 1000 * cam.perspective.znear;
    model.cameras.push_back(cam);
    tinygltf::Node cn;
    cn.name = "view";
    cn.camera = 0;
    cn.translation = {eye.x(), eye.y(), eye.z()};
    cn.rotation = {q.x(), q.y(), q.z(), q.w()};
    model.nodes.push_back(cn);
    scene.nodes.push_back(1);
}

// .gltf: the .bin and the images first, each through its own temporary name, then the JSON; on
// failure, what was written is removed.
void write_text_gltf(const std::string& path, tinygltf::TinyGLTF& gltf, tinygltf::Model& model, const std::vector<std::vector<unsigned char>>& encoded,
                     const std::vector<std::size_t>& image_part, bool jpeg)
{
    const std::filesystem::path out(path);
    const std::string stem = out.stem().string();
    const std::vector<unsigned char>& buf = model.buffers[0].data;
    std::vector<std::filesystem::path> written;
    try {
        const std::filesystem::path dir = out.parent_path();
        const std::string bin = stem + ".bin";
        write_bytes((dir / bin).string(), buf.data(), buf.size());
        written.push_back(dir / bin);
        for (std::size_t i = 0; i < model.images.size(); ++i) {
            const std::filesystem::path img = dir / (model.images[i].name + (jpeg ? ".jpg" : ".png"));
            const std::vector<unsigned char>& bytes = encoded[image_part[i]];
            write_bytes(img.string(), bytes.data(), bytes.size());
            written.push_back(img);
        }
        // tinygltf writes a buffer with a uri to that file itself: give it the data and the name,
        // and let it write into a scratch copy we then discard.
        model.buffers[0].uri = uri_of(bin);
        write_atomically(path, [&](const std::string& tmp) {
            const std::filesystem::path scratch = std::filesystem::path(tmp).parent_path() / ("." + stem + ".scratch" + std::to_string(::getpid()));
            std::filesystem::create_directory(scratch);
            const std::filesystem::path json = scratch / (stem + ".gltf");
            const bool ok = gltf.WriteGltfSceneToFile(&model, json.string(), false, false, true, false);
            std::error_code ec;
            if (ok) std::filesystem::rename(json, tmp, ec);
            std::filesystem::remove_all(scratch);
            if (!ok || ec) throw InputError(path, "cannot write glTF");
        });
    } catch (...) {
        std::error_code ec;
        for (const auto& f : written) std::filesystem::remove(f, ec);
        throw;
    }
}

}   // namespace

void write_gltf(const std::string& path, const GltfAsset& asset, const GltfOptions& opt)
{
    const bool binary = ends_with_ci(path, ".glb");
    if (!binary && !ends_with_ci(path, ".gltf")) throw InputError(path, "glTF output must end in .glb or .gltf");
    std::size_t triangles = 0;
    for (const Mesh& m : asset.parts) triangles += m.triangle_count();
    if (triangles == 0) throw InputError(path, "refusing to write an empty mesh");
    check_output_folder(path);
    HOMOTEX_CHECK(asset.textures.empty() || asset.textures.size() == asset.parts.size(), "one texture per part");
    const bool textured = !asset.textures.empty();
    // The pages encoded first (each in bands on all threads, core/png.h).
    std::vector<std::vector<unsigned char>> encoded(asset.textures.size());
    tbb::parallel_for(std::size_t(0), encoded.size(), [&](std::size_t pi) {
        if (asset.parts[pi].triangle_count() > 0) encoded[pi] = encode(asset.textures[pi], opt.jpeg);
    });
    std::vector<std::size_t> image_part;   // the part each image shows
    const Mat3 R = opt.to_gltf * opt.axes;
    const std::string stem = std::filesystem::path(path).stem().string();

    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = opt.generator;
    model.asset.copyright = opt.copyright;
    {
        nlohmann::json extras = opt.extras_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(opt.extras_json);
        nlohmann::json rot = nlohmann::json::array();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) rot.push_back(R(r, c));
        extras["world_to_gltf"] = {{"rotation", rot}, {"metres_per_unit", opt.metres_per_unit}, {"origin", {opt.origin.x(), opt.origin.y(), opt.origin.z()}}};
        model.asset.extras = to_value(extras);
    }
    model.buffers.resize(1);
    tinygltf::Mesh mesh;
    mesh.name = opt.name;

    const std::vector<unsigned char> no_image;
    for (std::size_t pi = 0; pi < asset.parts.size(); ++pi) {
        const Mesh& m = asset.parts[pi];
        if (m.triangle_count() == 0) continue;
        tinygltf::Primitive prim = add_geometry(model, m, R, opt, textured);
        prim.material = add_material(model, pi, opt, textured, binary, stem, textured ? encoded[pi] : no_image, image_part);
        mesh.primitives.push_back(prim);
    }
    if (textured) {
        tinygltf::Sampler s;
        s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
        s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
        s.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
        s.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
        model.samplers.push_back(s);
    }
    if (opt.unlit) model.extensionsUsed.push_back("KHR_materials_unlit");
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.mesh = 0;
    node.name = opt.name;
    if (!opt.extras_json.empty()) node.extras = to_value(nlohmann::json::parse(opt.extras_json));
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.name = opt.name;
    scene.nodes.push_back(0);
    if (opt.camera) add_camera(model, scene, R, opt);
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    tinygltf::TinyGLTF gltf;
    gltf.SetImageWriter(no_image_writer, nullptr);
    if (binary) {
        write_atomically(path, [&](const std::string& tmp) {
            if (!gltf.WriteGltfSceneToFile(&model, tmp, true, true, false, true)) throw InputError(path, "cannot write glTF");
        });
        return;
    }
    write_text_gltf(path, gltf, model, encoded, image_part, opt.jpeg);
}

void write_glb(const std::string& path, const Mesh& m, const GltfOptions& opt)
{
    if (!ends_with_ci(path, ".glb")) throw InputError(path, "glTF output must end in .glb");
    GltfAsset a;
    a.parts.push_back(m);
    write_gltf(path, a, opt);
}

}   // namespace homotex
