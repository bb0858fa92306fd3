#include "extract/mesh_io.h"

#include "core/error.h"
#include "core/file_util.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <filesystem>

namespace homotex {

namespace {
using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;
}

void write_mesh_file(const std::string& path, const Mesh& m)
{
    if (!(ends_with_ci(path, ".ply") || ends_with_ci(path, ".obj"))) throw InputError(path, "mesh output must end in .ply or .obj");
    OMesh om;
    om.request_vertex_normals();
    std::vector<OMesh::VertexHandle> vh(m.vertex_count());
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
        vh[i] = om.add_vertex(OMesh::Point(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]));
        if (!m.normals.empty()) om.set_normal(vh[i], OMesh::Normal(m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]));
    }
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const auto f = om.add_face(vh[m.indices[3 * t]], vh[m.indices[3 * t + 1]], vh[m.indices[3 * t + 2]]);
        if (!f.is_valid()) throw InputError(path, "the mesh is not manifold (triangle " + std::to_string(t) + "); cannot write it");
    }
    OpenMesh::IO::Options o;
    if (!m.normals.empty()) o += OpenMesh::IO::Options::VertexNormal;
    if (ends_with_ci(path, ".ply")) o += OpenMesh::IO::Options::Binary;
    write_atomically(path, [&](const std::string& tmp) {
        if (!OpenMesh::IO::write_mesh(om, tmp, o)) throw InputError(path, "cannot write mesh");
    });
}

Mesh read_mesh_file(const std::string& path)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
    OMesh om;
    om.request_vertex_normals();
    OpenMesh::IO::Options o = OpenMesh::IO::Options::VertexNormal;
    if (!OpenMesh::IO::read_mesh(om, path, o)) throw InputError(path, "cannot read mesh");
    Mesh m;
    for (auto v : om.vertices()) {
        const auto& p = om.point(v);
        m.positions.insert(m.positions.end(), {p[0], p[1], p[2]});
        if (o.check(OpenMesh::IO::Options::VertexNormal)) {
            const auto& n = om.normal(v);
            m.normals.insert(m.normals.end(), {n[0], n[1], n[2]});
        }
    }
    for (auto f : om.faces()) {
        std::uint32_t ids[3];
        int k = 0;
        for (auto v : om.fv_range(f)) {
            if (k < 3) ids[k] = std::uint32_t(v.idx());
            ++k;
        }
        if (k != 3) throw InputError(path, "has a face that is not a triangle");
        m.indices.insert(m.indices.end(), ids, ids + 3);
    }
    return m;
}

}   // namespace homotex
