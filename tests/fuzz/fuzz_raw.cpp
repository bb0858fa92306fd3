// Headerless raw data with the raw options: the first 8 bytes of the input choose the layout
// (dims 1..64 each, one of the ten voxel types, the byte order, a header of 0..255 bytes); the
// rest is the file.
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace homotex;
    if (size < 8) return 0;
    static const char* const types[] = {"uint8", "int8", "uint16", "int16", "uint32", "int32", "uint64", "int64", "float32", "float64"};
    RawLayout raw;
    for (int a = 0; a < 3; ++a) raw.dims[a] = 1 + data[a] % 64;
    raw.type = parse_voxel_type(types[data[3] % 10]);
    raw.big_endian = data[4] & 1;
    raw.header_bytes = data[5];
    raw.spacing = Vec3(0.5 + data[6] % 4, 1.0, 0.25 * (1 + data[7] % 8));
    fuzz::read_volume_input("input.raw", data + 8, size - 8, &raw);
    return 0;
}
