// The NIfTI reader on a .nii file (NIfTI-1 or -2, header and voxels in one file).
#include "core/volume_io.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace homotex;
    const std::string path = fuzz::write_input("input.nii", data, size);
    ReadOptions opt;
    opt.max_voxels = fuzz::max_voxels;
    fuzz::expect_input_error_only([&] { read_volume(path, opt); });
    return 0;
}
