// libFuzzer target: OpenVDB files through ReadVdbGrids and ReadVdb (the first float grid, and a grid
// by name). OpenVDB's own parser is not instrumented; volart's code around it is: the grid's type,
// box and transform checks and the copy into the dense grid.
#include "tests/fuzz/fuzz_reader.hpp"
#include "volart/vdb.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = volart::fuzz::WriteInput(data, size, "input.vdb");
    volart::fuzz::Expect([&] { volart::ReadVdbGrids(path); });
    volart::fuzz::Expect([&] { volart::ReadVdb(path); });
    volart::fuzz::Expect([&] { volart::ReadVdb(path, "density"); });
    return 0;
}
