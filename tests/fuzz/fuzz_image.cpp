// The pattern image loader on PNG and JPEG bytes (decode_image: what read_image does with a PNG or
// JPEG file's bytes; the format is told by its signature).
#include "core/image.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace homotex;
    fuzz::expect_input_error_only([&] { decode_image(data, size, "pattern", fuzz::max_pixels); });
    return 0;
}
