// The glTF reader (what homotex render reads) on a .glb, and on the same bytes as a .gltf (JSON
// with its buffers and images as URIs, none of which exist beside it but data: ones).
#include "export/gltf_reader.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace homotex;
    const std::string glb = fuzz::write_input("input.glb", data, size);
    fuzz::expect_input_error_only([&] { read_gltf(glb, fuzz::max_pixels); });
    const std::string gltf = fuzz::write_input("input.gltf", data, size);
    fuzz::expect_input_error_only([&] { read_gltf(gltf, fuzz::max_pixels); });
    return 0;
}
