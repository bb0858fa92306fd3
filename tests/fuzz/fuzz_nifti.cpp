// The NIfTI reader on a .nii file (NIfTI-1 or -2, header and voxels in one file).
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    homotex::fuzz::read_volume_input("input.nii", data, size);
    return 0;
}
