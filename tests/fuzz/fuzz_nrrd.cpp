// The NRRD reader: the input as an attached .nrrd; and, when it names a detached data file, the
// same bytes as a .nhdr whose data file is detached.raw in the same folder (the rest of the
// input's last 64 bytes), so both layouts are reached.
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    homotex::fuzz::read_attached_and_detached("input.nrrd", "input.nhdr", data, size);
    return 0;
}
