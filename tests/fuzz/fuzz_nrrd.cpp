// libFuzzer target: NRRD headers and data (attached, detached, raw, gzip, bzip2, ascii) through
// ReadNrrd and ReadNrrdChannels, data files confined to the input's folder.
#include "tests/fuzz/fuzz_reader.hpp"
#include "volart/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = volart::fuzz::WriteInput(data, size, "input.nrrd");
    // A detached header may point at the input itself as its data.
    volart::fuzz::WriteInput(data, size, "input.raw");
    const volart::NrrdReadOptions confined{true};
    volart::fuzz::Expect([&] { volart::ReadNrrd(path, confined); });
    volart::fuzz::Expect([&] { volart::ReadNrrdChannels(path, nullptr, confined); });
    return 0;
}
