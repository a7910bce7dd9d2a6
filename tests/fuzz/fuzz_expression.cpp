// libFuzzer target: the expression language, as a user's --expr or a scene's expression reaches it:
// Parse (with the parameters a and b), then what every parsed expression must survive: its
// properties, its OpenCL C (ToOpenCL) and the host evaluator at points inside and beyond a grid.
#include <cmath>
#include <string>

#include "tests/fuzz/fuzz_reader.hpp"
#include "volart/expression.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    volart::fuzz::Expect([&] {
        const volart::Expression e = volart::Expression::Parse(text, {"a", "b"});
        (void)e.IsConstant();
        (void)e.UsesNoise();
        (void)e.ToOpenCL("f");
        for (const glm::dvec3 p : {glm::dvec3(0.0), glm::dvec3(0.5, -2.0, 7.25),
                                   glm::dvec3(1e30, -1e-30, NAN)})
            (void)e.Evaluate(p, glm::fract(p), {0.25, -3.0});
    });
    return 0;
}
