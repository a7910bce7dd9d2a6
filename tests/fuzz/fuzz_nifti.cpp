// libFuzzer target: NIfTI-1 and NIfTI-2 files, plain and gzip, through ReadNifti.
#include "tests/fuzz/fuzz_reader.hpp"
#include "volart/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = volart::fuzz::WriteInput(data, size, "input.nii");
    volart::fuzz::Expect([&] { volart::ReadNifti(path); });
    return 0;
}
