#include "export/gltf_reader.h"

#include "core/error.h"
#include "core/file_util.h"
#include "core/image.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <set>

namespace homotex {

namespace {

// The most elements an accessor may have to be read (2^28: 4 GB of float positions).
constexpr std::size_t max_gltf_elements = std::size_t(1) << 28;

struct Decoded {
    std::size_t max_pixels = max_image_pixels;
    std::vector<Image> images;
    std::string first_error;
};

// tinygltf's image callback: the PNG or JPEG bytes decoded (core/image.h) into float pixels, kept
// beside the model (tinygltf's own copy stays empty).
bool decode_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int, const unsigned char* bytes, int size, void* user)
{
    auto* out = static_cast<Decoded*>(user);
    Image img;
    try {
        img = homotex::decode_image(bytes, size > 0 ? std::size_t(size) : 0, "image " + std::to_string(index), out->max_pixels);
    } catch (const InputError& e) {
        if (err) *err = e.what();
        return false;
    }
    if (std::size_t(index) >= out->images.size()) out->images.resize(std::size_t(index) + 1);
    image->width = img.width;
    image->height = img.height;
    image->component = img.channels;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    out->images[std::size_t(index)] = std::move(img);
    return true;
}

// tinygltf's file access for a .gltf's external buffers and images: only files inside the asset's
// own folder (its canonical path, the user data) are read. A URI that leads out of it ("../",
// percent-encoded or not, which tinygltf decodes first; a symbolic link) or is absolute is
// refused by name, not reported as a missing file.
bool exists_for_reader(const std::string&, void*) { return true; }   // (read_inside tells what is wrong)
std::string expand_nothing(const std::string& p, void*) { return p; }
bool read_inside(std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user)
{
    const std::filesystem::path& folder = *static_cast<const std::filesystem::path*>(user);
    std::error_code ec;
    const std::filesystem::path real = std::filesystem::weakly_canonical(file, ec);
    const auto [f, r] = std::mismatch(folder.begin(), folder.end(), real.begin(), real.end());
    if (ec || f != folder.end() || r == real.end()) {
        if (err) *err += "the URI of " + file + " leads outside the asset's folder";
        return false;
    }
    std::ifstream in(real, std::ios::binary);
    if (!in) {
        if (err) *err += "file not found: " + real.string();
        return false;
    }
    out->assign(std::istreambuf_iterator<char>(in), {});
    return true;
}
bool write_nowhere(std::string* err, const std::string&, const std::vector<unsigned char>&, void*)
{
    if (err) *err += "the reader writes no files";
    return false;
}

// What tinygltf lets pass or misreports, checked in the file's own JSON (a .glb's first chunk,
// whose length is not trusted either) before tinygltf reads it: a bufferView's byteStride that is
// no unsigned number (negative, fractional; tinygltf reads it as "tightly packed"), and an
// absolute URI or one with a scheme other than data: (tinygltf looks for it inside the folder
// and says "File not found").
void check_json(const std::string& path, bool binary)
{
    std::ifstream f(path, std::ios::binary);
    std::string json;
    if (binary) {   // the header and the first chunk's, then that chunk alone (not the pages after it)
        char head[20];
        std::error_code ec;
        const std::uintmax_t size = std::filesystem::file_size(path, ec);
        // (Checked here: tinygltf indexes an empty file's bytes and throws std::out_of_range.)
        if (!f.read(head, sizeof head))
            throw InputError(path,
                             "is too short for binary glTF (" + std::to_string(ec ? 0 : size) +
                                 " bytes; a .glb starts with a 12-byte header and an 8-byte chunk header)");
        if (std::memcmp(head, "glTF", 4) != 0) throw InputError(path, "is not binary glTF (its first 4 bytes are not 'glTF')");
        std::uint32_t length = 0;
        std::memcpy(&length, head + 12, 4);
        if (ec || length > size - 20) throw InputError(path, "its JSON chunk's length runs past the end of the file");
        json.resize(length);
        if (!f.read(json.data(), std::streamsize(length))) return;
    } else {
        json.assign(std::istreambuf_iterator<char>(f), {});
    }
    const nlohmann::json j = nlohmann::json::parse(json, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return;   // (tinygltf will say what is wrong)
    // Extensions an asset requires, which a reader must understand to draw it at all (glTF 2.0,
    // 3.12): those this reader does not know are named and refused, not drawn wrong.
    if (j.contains("extensionsRequired") && j["extensionsRequired"].is_array())
        for (const nlohmann::json& e : j["extensionsRequired"]) {
            static const std::set<std::string> known{"KHR_materials_unlit"};   // shading only: drawn as the page's colours
            const std::string name = e.is_string() ? e.get<std::string>() : e.dump();
            if (!known.count(name))
                throw InputError(
                    path, "requires the glTF extension " + name + ", which this reader does not support (it reads " + *known.begin() + " and plain glTF 2.0)");
        }
    // Every bufferView within its buffer's byteLength, before tinygltf hands an image's view to the
    // image decoder as a pointer and a length it does not check (found by tests/fuzz/fuzz_gltf: a
    // view past a shortened buffer was read past its end).
    const nlohmann::json* buffers = j.contains("buffers") && j["buffers"].is_array() ? &j["buffers"] : nullptr;
    for (std::size_t i = 0; j.contains("bufferViews") && j["bufferViews"].is_array() && i < j["bufferViews"].size(); ++i) {
        const nlohmann::json& v = j["bufferViews"][i];
        if (!v.is_object()) continue;
        if (v.contains("byteStride") && !v["byteStride"].is_number_unsigned())
            throw InputError(path, "bufferView " + std::to_string(i) + ": byteStride " + v["byteStride"].dump() + " (glTF: a multiple of 4 from 4 to 252)");
        const auto count = [&](const char* key) -> std::optional<std::uint64_t> {
            if (!v.contains(key)) return std::uint64_t(0);
            if (!v[key].is_number_unsigned()) return std::nullopt;
            return v[key].get<std::uint64_t>();
        };
        const std::optional<std::uint64_t> offset = count("byteOffset"), length = count("byteLength"), b = count("buffer");
        if (!offset || !length || !b)
            throw InputError(path, "bufferView " + std::to_string(i) + ": its buffer, byteOffset and byteLength must be whole numbers");
        if (!buffers || *b >= buffers->size() || !(*buffers)[*b].is_object() || !(*buffers)[*b].contains("byteLength") ||
            !(*buffers)[*b]["byteLength"].is_number_unsigned())
            throw InputError(path, "bufferView " + std::to_string(i) + ": buffer " + std::to_string(*b) + " is missing or has no byteLength");
        const std::uint64_t have = (*buffers)[*b]["byteLength"].get<std::uint64_t>();
        if (*offset > have || *length > have - *offset)
            throw InputError(path,
                             "bufferView " + std::to_string(i) + " reaches past the end of buffer " + std::to_string(*b) + " (offset " +
                                 std::to_string(*offset) + " + length " + std::to_string(*length) + " > " + std::to_string(have) + " bytes)");
    }
    for (const char* kind : {"buffers", "images"}) {
        if (!j.contains(kind) || !j[kind].is_array()) continue;
        for (std::size_t i = 0; i < j[kind].size(); ++i) {
            const nlohmann::json& e = j[kind][i];
            if (!e.is_object() || !e.contains("uri") || !e["uri"].is_string()) continue;
            const std::string uri = e["uri"].get<std::string>();
            if (uri.rfind("data:", 0) == 0) continue;
            const std::size_t colon = uri.find(':'), slash = uri.find('/');
            if (!uri.empty() && (uri[0] == '/' || uri[0] == '\\' || (colon != std::string::npos && (slash == std::string::npos || colon < slash))))
                throw InputError(path,
                                 std::string(kind) + " " + std::to_string(i) + ": the URI " + uri + " is absolute; homotex reads files beside the asset only");
        }
    }
}

// Where an accessor's elements start in their buffer, and the stride between them, with every
// size, offset and count the file gives checked before use (none may wrap a size_t): the view
// within its buffer, the accessor within its view, a stride of glTF's 4 to 252 bytes, the last
// element within the view. `element`: the bytes of one element.
struct Span {
    std::size_t start = 0, stride = 0;
};
Span accessor_span(const tinygltf::Model& m, const tinygltf::Accessor& a, std::size_t element, const std::string& path, const std::string& what)
{
    if (a.bufferView < 0 || std::size_t(a.bufferView) >= m.bufferViews.size()) throw InputError(path, what + ": its bufferView does not exist");
    const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
    if (v.buffer < 0 || std::size_t(v.buffer) >= m.buffers.size()) throw InputError(path, what + ": its buffer does not exist");
    const std::size_t size = m.buffers[std::size_t(v.buffer)].data.size();
    if (v.byteOffset > size || v.byteLength > size - v.byteOffset) throw InputError(path, what + ": its bufferView reaches past the end of its buffer");
    if (v.byteStride != 0 && (v.byteStride < 4 || v.byteStride > 252 || v.byteStride % 4 != 0))
        throw InputError(path, what + ": byteStride " + std::to_string(static_cast<long long>(v.byteStride)) + " (glTF: a multiple of 4 from 4 to 252)");
    const std::size_t stride = v.byteStride ? v.byteStride : element;
    if (v.byteStride != 0 && v.byteStride < element)
        throw InputError(path, what + ": byteStride " + std::to_string(v.byteStride) + " is shorter than an element");
    if (a.byteOffset > v.byteLength || element > v.byteLength - a.byteOffset) {
        if (a.count == 0) return {v.byteOffset, stride};
        throw InputError(path, what + " reaches past the end of its bufferView");
    }
    if (a.count > 0 && (a.count - 1) > (v.byteLength - a.byteOffset - element) / stride)
        throw InputError(path, what + " reaches past the end of its bufferView");
    return {v.byteOffset + a.byteOffset, stride};
}

// The float values of an accessor, `comps` per element (normalized integers scaled to 0..1 or
// -1..1 as glTF defines).
std::vector<float> read_floats(const tinygltf::Model& m, int accessor, int comps, const std::string& path, const char* what)
{
    const tinygltf::Accessor& a = m.accessors.at(std::size_t(accessor));
    const int n_comps = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
    if (n_comps != comps) throw InputError(path, std::string(what) + " has " + std::to_string(n_comps) + " components, expected " + std::to_string(comps));
    if (a.count > max_gltf_elements)
        throw InputError(path,
                         std::string(what) + ": count " + std::to_string(a.count) + " is past what homotex reads (" + std::to_string(max_gltf_elements) + ")");
    if (a.bufferView < 0) return std::vector<float>(a.count * std::size_t(comps), 0.0f);   // all zeros (sparse accessors are not read)
    const int csize = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
    if (csize <= 0) throw InputError(path, std::string(what) + " has an unknown component type");
    const auto [start, stride] = accessor_span(m, a, std::size_t(csize * comps), path, what);
    const tinygltf::Buffer& b = m.buffers[std::size_t(m.bufferViews[std::size_t(a.bufferView)].buffer)];
    std::vector<float> out(a.count * std::size_t(comps), 0.0f);
    for (std::size_t i = 0; i < a.count; ++i)
        for (int c = 0; c < comps; ++c) {
            const unsigned char* p = b.data.data() + start + i * stride + std::size_t(c * csize);
            float x = 0;
            switch (a.componentType) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&x, p, 4); break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: x = a.normalized ? float(*p) / 255.0f : float(*p); break;
            case TINYGLTF_COMPONENT_TYPE_BYTE: x = a.normalized ? std::max(float(std::int8_t(*p)) / 127.0f, -1.0f) : float(std::int8_t(*p)); break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t u;
                std::memcpy(&u, p, 2);
                x = a.normalized ? float(u) / 65535.0f : float(u);
                break;
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                std::int16_t s;
                std::memcpy(&s, p, 2);
                x = a.normalized ? std::max(float(s) / 32767.0f, -1.0f) : float(s);
                break;
            }
            default: throw InputError(path, std::string(what) + " has a component type this reader does not take");
            }
            out[i * std::size_t(comps) + std::size_t(c)] = x;
        }
    return out;
}

std::vector<std::uint32_t> read_indices(const tinygltf::Model& m, int accessor, const std::string& path)
{
    const tinygltf::Accessor& a = m.accessors.at(std::size_t(accessor));
    if (a.type != TINYGLTF_TYPE_SCALAR || a.bufferView < 0) throw InputError(path, "indices are not a scalar accessor with data");
    if (a.count > max_gltf_elements)
        throw InputError(path, "indices: count " + std::to_string(a.count) + " is past what homotex reads (" + std::to_string(max_gltf_elements) + ")");
    const int csize = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
    if (csize <= 0) throw InputError(path, "indices must be unsigned byte, short or int");
    const auto [start, stride] = accessor_span(m, a, std::size_t(csize), path, "indices");
    const tinygltf::Buffer& b = m.buffers[std::size_t(m.bufferViews[std::size_t(a.bufferView)].buffer)];
    std::vector<std::uint32_t> out(a.count);
    for (std::size_t i = 0; i < a.count; ++i) {
        const unsigned char* p = b.data.data() + start + i * stride;
        switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: out[i] = *p; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            std::uint16_t u;
            std::memcpy(&u, p, 2);
            out[i] = u;
            break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: std::memcpy(&out[i], p, 4); break;
        default: throw InputError(path, "indices must be unsigned byte, short or int");
        }
    }
    return out;
}

Eigen::Affine3d node_transform(const tinygltf::Node& n)
{
    Eigen::Affine3d t = Eigen::Affine3d::Identity();
    if (n.matrix.size() == 16) {
        Eigen::Matrix4d M;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) M(r, c) = n.matrix[std::size_t(4 * c + r)];
        t.matrix() = M;
        return t;
    }
    if (n.translation.size() == 3) t.translate(Vec3(n.translation[0], n.translation[1], n.translation[2]));
    if (n.rotation.size() == 4) t.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized());
    if (n.scale.size() == 3) t.scale(Vec3(n.scale[0], n.scale[1], n.scale[2]));
    return t;
}

double number(const tinygltf::Value& v) { return v.IsNumber() ? v.GetNumberAsDouble() : std::numeric_limits<double>::quiet_NaN(); }

std::optional<Vec3> vec3(const tinygltf::Value& v)
{
    if (!v.IsArray() || v.ArrayLen() != 3) return std::nullopt;
    const Vec3 p(number(v.Get(0)), number(v.Get(1)), number(v.Get(2)));
    if (!p.allFinite()) return std::nullopt;
    return p;
}

// The file parsed by tinygltf, its images decoded into `decoded`, its URIs read only from inside
// the asset's folder.
tinygltf::Model load_model(const std::string& path, Decoded& decoded)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
    const bool binary = ends_with_ci(path, ".glb");
    if (!binary && !ends_with_ci(path, ".gltf")) throw InputError(path, "expected a .glb or .gltf file");
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(decode_image, &decoded);
    std::error_code fec;
    std::filesystem::path folder = std::filesystem::canonical(std::filesystem::absolute(path).parent_path(), fec);
    if (fec) folder = std::filesystem::absolute(path).parent_path();
    loader.SetFsCallbacks({&exists_for_reader, &expand_nothing, &read_inside, &write_nowhere, &folder});
    check_json(path, binary);
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    try {
        ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path) : loader.LoadASCIIFromFile(&model, &err, &warn, path);
    } catch (const std::exception& e) {   // tinygltf's own checks throw on some malformed files
        throw InputError(path, "cannot read glTF: " + one_line(e.what()));
    }
    if (!ok) throw InputError(path, "cannot read glTF: " + one_line(err.empty() ? warn : err));
    return model;
}

// What homotex wrote in asset.extras: the world-to-glTF transform (and the origin --center
// moved), the surface's box.
void read_homotex_extras(const tinygltf::Model& model, GltfScene& s)
{
    const tinygltf::Value& extras = model.asset.extras;
    if (!extras.IsObject()) return;
    if (extras.Has("world_to_gltf")) {
        const tinygltf::Value& w = extras.Get("world_to_gltf");
        const tinygltf::Value& rot = w.Get("rotation");
        const double mpu = number(w.Get("metres_per_unit"));
        if (rot.IsArray() && rot.ArrayLen() == 9 && mpu > 0) {
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) s.world_to_gltf(r, c) = number(rot.Get(3 * r + c));
            if (s.world_to_gltf.allFinite() && std::abs(s.world_to_gltf.determinant()) > 1e-9) {
                s.world_frame = true;
                s.metres_per_unit = mpu;
                // Written since 2026-12-21 (--center); before, the origin was the world's.
                if (w.Has("origin"))
                    if (const auto o = vec3(w.Get("origin")); o && o->allFinite()) s.origin = *o;
            }
        }
    }
    if (extras.Has("homotex") && extras.Get("homotex").Has("surface_box")) {
        const tinygltf::Value& b = extras.Get("homotex").Get("surface_box");
        const auto lo = vec3(b.Get("lo")), hi = vec3(b.Get("hi"));
        if (lo && hi && (hi->array() > lo->array()).all()) s.surface_box = Box{*lo, *hi};
    }
}

// One triangle primitive, its positions and normals carried by T (the node's transform into the
// scene's frame), appended to s with its texture (an index into the decoded images, or -1) and
// base colour.
void add_primitive(const tinygltf::Model& model, const tinygltf::Primitive& prim, const Eigen::Affine3d& T, const Decoded& decoded, const std::string& path,
                   GltfScene& s)
{
    const Mat3 L = T.linear();
    const Mat3 NL = L.inverse().transpose();
    const auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) throw InputError(path, "a primitive has no POSITION");
    Mesh m;
    m.positions = read_floats(model, pos_it->second, 3, path, "POSITION");
    const std::size_t nv = m.vertex_count();
    for (std::size_t i = 0; i < nv; ++i) {
        const Vec3 p = T * mesh_vertex(m, std::uint32_t(i));
        for (int k = 0; k < 3; ++k) m.positions[3 * i + std::size_t(k)] = float(p[k]);
    }
    if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
        m.normals = read_floats(model, it->second, 3, path, "NORMAL");
        if (m.normals.size() != 3 * nv) throw InputError(path, "NORMAL and POSITION counts differ");
        for (std::size_t i = 0; i < nv; ++i) {
            Vec3 q = NL * Vec3(m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]);
            if (q.norm() > 0) q.normalize();
            for (int k = 0; k < 3; ++k) m.normals[3 * i + std::size_t(k)] = float(q[k]);
        }
    }
    if (auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end()) {
        m.uvs = read_floats(model, it->second, 2, path, "TEXCOORD_0");
        if (m.uvs.size() != 2 * nv) throw InputError(path, "TEXCOORD_0 and POSITION counts differ");
    }
    if (prim.indices >= 0) {
        m.indices = read_indices(model, prim.indices, path);
    } else {
        m.indices.resize(nv);
        for (std::size_t i = 0; i < nv; ++i) m.indices[i] = std::uint32_t(i);
    }
    if (m.indices.size() % 3) throw InputError(path, "a triangle primitive's index count is not a multiple of 3");
    for (std::uint32_t i : m.indices)
        if (i >= nv) throw InputError(path, "an index points past the vertices");
    if (L.determinant() < 0)
        for (std::size_t t = 0; t < m.indices.size(); t += 3) std::swap(m.indices[t + 1], m.indices[t + 2]);
    int tex = -1;
    Color base{1, 1, 1, 1};
    if (prim.material >= 0 && std::size_t(prim.material) < model.materials.size()) {
        const tinygltf::PbrMetallicRoughness& pbr = model.materials[std::size_t(prim.material)].pbrMetallicRoughness;
        for (int k = 0; k < 4 && k < int(pbr.baseColorFactor.size()); ++k) base[std::size_t(k)] = float(pbr.baseColorFactor[std::size_t(k)]);
        const int ti = pbr.baseColorTexture.index;
        if (ti >= 0 && std::size_t(ti) < model.textures.size() && !m.uvs.empty()) {
            const int src = model.textures[std::size_t(ti)].source;
            if (src >= 0 && std::size_t(src) < decoded.images.size() && decoded.images[std::size_t(src)].width > 0) {
                // One texture per image, shared by the parts that use it.
                tex = src;
            }
        }
    }
    s.asset.parts.push_back(std::move(m));
    s.texture_of.push_back(tex);
    s.base_colour.push_back(base);
}

// The camera's target moved to the scene's depth, so that it means something (pixel footprints,
// --view).
void aim_at_scene(GltfScene& s)
{
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
    for (const Mesh& m : s.asset.parts)
        for (std::size_t i = 0; i < m.vertex_count(); ++i) {
            const Vec3 p(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
            lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
        }
    const Vec3 fwd = s.camera->target - s.camera->eye;
    const double dist = (0.5 * (lo + hi) - s.camera->eye).dot(fwd);
    if (dist > 0) s.camera->target = s.camera->eye + dist * fwd;
}

}   // namespace

GltfScene read_gltf(const std::string& path, std::size_t max_pixels)
{
    Decoded decoded;
    decoded.max_pixels = max_pixels;
    const tinygltf::Model model = load_model(path, decoded);
    GltfScene s;
    read_homotex_extras(model, s);
    // glTF space to the frame the scene is returned in.
    Eigen::Affine3d to_out = Eigen::Affine3d::Identity();
    if (s.world_frame) {
        to_out.linear() = s.world_to_gltf.inverse() / s.metres_per_unit;
        to_out.translation() = s.origin;
    }

    const int scene_index = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (model.scenes.empty()) throw InputError(path, "has no scene");
    if (std::size_t(scene_index) >= model.scenes.size()) throw InputError(path, "its default scene does not exist");
    // glTF's nodes form strict trees: a node reached twice (a cycle, or two parents) is refused
    // before it could be walked exponentially often.
    std::vector<char> reached(model.nodes.size(), 0);
    std::function<void(int, const Eigen::Affine3d&, int)> visit = [&](int ni, const Eigen::Affine3d& parent, int depth) {
        if (ni < 0 || std::size_t(ni) >= model.nodes.size()) throw InputError(path, "node " + std::to_string(ni) + " does not exist");
        if (reached[std::size_t(ni)] || depth > 64)
            throw InputError(path, "has a node tree that is not a tree (node " + std::to_string(ni) + " is reached twice)");
        reached[std::size_t(ni)] = 1;
        const tinygltf::Node& n = model.nodes[std::size_t(ni)];
        const Eigen::Affine3d t = parent * node_transform(n);
        const Eigen::Affine3d T = to_out * t;
        if (n.camera >= 0 && !s.camera && std::size_t(n.camera) < model.cameras.size() && model.cameras[std::size_t(n.camera)].type == "perspective") {
            const tinygltf::Camera& c = model.cameras[std::size_t(n.camera)];
            Camera cam;
            cam.eye = T * Vec3::Zero();
            const Vec3 fwd = (T.linear() * -Vec3::UnitZ()).normalized();
            cam.up = (T.linear() * Vec3::UnitY()).normalized();
            cam.target = cam.eye + fwd;   // moved to the scene's depth below
            cam.yfov_deg = c.perspective.yfov * 180 / M_PI;
            s.camera = cam;
        }
        if (n.mesh >= 0) {
            if (std::size_t(n.mesh) >= model.meshes.size()) throw InputError(path, "a node names a mesh that does not exist");
            for (const tinygltf::Primitive& prim : model.meshes[std::size_t(n.mesh)].primitives)
                if (prim.mode == TINYGLTF_MODE_TRIANGLES) add_primitive(model, prim, T, decoded, path, s);
        }
        for (int c : n.children) visit(c, t, depth + 1);
    };
    for (int ni : model.scenes[std::size_t(scene_index)].nodes) visit(ni, Eigen::Affine3d::Identity(), 0);
    if (s.asset.parts.empty()) throw InputError(path, "has no triangles");
    s.asset.textures = std::move(decoded.images);
    if (s.camera) aim_at_scene(s);
    return s;
}

}   // namespace homotex
