// The NIfTI reader on a .nii.gz file: the input is the compressed file itself, so the fuzzer
// reaches the gzip layer (corrupt streams, wrong CRCs, truncation) as well as the header.
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    homotex::fuzz::read_volume_input("input.nii.gz", data, size);
    return 0;
}
