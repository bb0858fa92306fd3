// The NIfTI reader on a .nii.gz file: the input is the compressed file itself, so the fuzzer
// reaches the gzip layer (corrupt streams, wrong CRCs, truncation) as well as the header.
#include "core/volume_io.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace homotex;
    const std::string path = fuzz::write_input("input.nii.gz", data, size);
    ReadOptions opt;
    opt.max_voxels = fuzz::max_voxels;
    fuzz::expect_input_error_only([&] { read_volume(path, opt); });
    return 0;
}
