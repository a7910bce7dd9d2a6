// Regression images (issue 15): renders an example scene at a reduced size, the longer side
// kSize pixels, and compares its PNG with the stored reference by PSNR over the colour channels.
// Golden images guard the figures against regressions; the kernels' references (tests/reference)
// are what says they are right. A reference changes only through tests/regression/update.sh.
//
// Usage: regression_render SCENE.json REFERENCE.png MIN_PSNR_DB [--update] [--keep DIR]
//   --update  write the render as the reference instead of comparing
//   --keep    write the render into DIR too, to look at it (on failure it is always kept beside
//             the reference's name in the current folder)
#include <OpenImageIO/imagebuf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "volart/context.hpp"
#include "volart/error.hpp"
#include "volart/scene.hpp"

namespace fs = std::filesystem;

namespace {

constexpr int kSize = 128;

// The pixels of a PNG as floats in [0, 1], RGB.
std::vector<float> ReadRgb(const fs::path& path, int* width, int* height) {
    OIIO::ImageBuf buf(path.string());
    if (!buf.read(0, 0, true, OIIO::TypeDesc::FLOAT))
        throw volart::IoError(path.string() + ": " + buf.geterror());
    const OIIO::ImageSpec& spec = buf.spec();
    *width = spec.width;
    *height = spec.height;
    std::vector<float> rgb(std::size_t(spec.width) * std::size_t(spec.height) * 3);
    buf.get_pixels(OIIO::ROI(0, spec.width, 0, spec.height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT,
                   rgb.data());
    return rgb;
}

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 4) {
        std::cerr << "usage: regression_render SCENE.json REFERENCE.png MIN_PSNR_DB [--update] "
                     "[--keep DIR]\n";
        return 2;
    }
    const fs::path scene_path = argv[1], reference = argv[2];
    const double min_psnr = std::stod(argv[3]);
    bool update = false;
    fs::path keep;
    for (int i = 4; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--update") update = true;
        if (a == "--keep" && i + 1 < argc) keep = argv[++i];
    }
    volart::Scene scene = volart::LoadScene(scene_path);
    auto& s = scene.settings;
    const int longest = std::max(s.width, s.height);
    s.width = std::max(1, int(std::lround(double(s.width) * kSize / longest)));
    s.height = std::max(1, int(std::lround(double(s.height) * kSize / longest)));
    volart::Context context(std::getenv("VOLART_DEVICE") ? "" : "cpu");
    const volart::ImageBuffers image = volart::RenderScene(context, scene);
    volart::OutputSpec output = scene.output;
    output.exr = false;
    output.name = reference.stem().string();
    if (update) {
        volart::WriteOutputs(output, image, reference.parent_path());
        std::cout << "wrote " << reference.string() << " (" << s.width << " x " << s.height
                  << ")\n";
        return 0;
    }
    const fs::path candidate_dir =
        keep.empty() ? fs::temp_directory_path() / "volart-regression" : keep;
    const fs::path candidate = volart::WriteOutputs(output, image, candidate_dir).front();
    if (!fs::exists(reference)) {
        std::cerr << reference.string()
                  << ": no reference image; make it with tests/regression/update.sh "
                  << scene_path.stem().string() << " (the render is " << candidate.string()
                  << ")\n";
        return 1;
    }
    int w0 = 0, h0 = 0, w1 = 0, h1 = 0;
    const std::vector<float> want = ReadRgb(reference, &w0, &h0);
    const std::vector<float> got = ReadRgb(candidate, &w1, &h1);
    if (w0 != w1 || h0 != h1) {
        std::cerr << scene_path.filename().string() << ": the render is " << w1 << " x " << h1
                  << ", the reference " << w0 << " x " << h0 << " (" << candidate.string() << ")\n";
        return 1;
    }
    double squared = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < want.size(); ++i) {
        const double d = double(got[i]) - double(want[i]);
        squared += d * d;
        worst = std::max(worst, std::abs(d));
    }
    const double mse = squared / double(want.size());
    const double psnr = mse == 0.0 ? INFINITY : 10.0 * std::log10(1.0 / mse);
    std::printf("%s: PSNR %.2f dB (at least %.1f), largest difference %.0f of 255, %d x %d\n",
                scene_path.filename().string().c_str(), psnr, min_psnr, worst * 255.0, w1, h1);
    if (psnr >= min_psnr) {
        if (keep.empty()) fs::remove(candidate);
        return 0;
    }
    std::printf("the render differs from %s: it is %s\n", reference.string().c_str(),
                candidate.string().c_str());
    return 1;
} catch (const std::exception& e) {
    std::cerr << "regression_render: " << argv[1] << ": " << e.what() << "\n";
    return 1;
}
