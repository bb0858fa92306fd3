// The MetaImage reader: the input as an .mha (header and samples in one file); and as an .mhd,
// whose ElementDataFile, when it names one, may be detached.raw in the same folder (the rest of
// the input's last 64 bytes), so both layouts are reached.
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    homotex::fuzz::read_attached_and_detached("input.mha", "input.mhd", data, size);
    return 0;
}
