// The Bezier patch reader (.bpt: the patch count, then per patch its degrees and control points).
#include "core/bezier.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace homotex;
    const std::string path = fuzz::write_input("input.bpt", data, size);
    fuzz::expect_input_error_only([&] { read_bpt(path); });
    return 0;
}
