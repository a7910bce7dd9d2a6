// libFuzzer target: scene files as a user's bytes reach them, parsed and validated with no device
// work: ParseScene, the animation key (Animation::Parse, which checks every frame's scene), and a
// --procedure text (ParseProcedureJson). Relative paths resolve in an empty folder of this process.
#include <string>

#include "tests/fuzz/fuzz_reader.hpp"
#include "volart/animation.hpp"
#include "volart/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const auto dir = volart::fuzz::WriteInput(data, size, "scene.json").parent_path();
    volart::fuzz::Expect([&] { volart::ParseScene(text, dir, "scene.json"); });
    volart::fuzz::Expect([&] { volart::Animation::Parse(text, dir, "scene.json"); });
    volart::fuzz::Expect([&] { volart::ParseProcedureJson(text, "--procedure"); });
    return 0;
}
