// The smallest complete use of volart from C++: load a CT scan, classify it, render it, write the
// image buffers.  Usage: minimal_render [VOLUME.nrrd] [OUT.png]
#include <iostream>
#include <volart/io.hpp>
#include <volart/model.hpp>
#include <volart/render.hpp>

int main(int argc, char** argv) try {
    const char* input = argc > 1 ? argv[1] : VOLART_DEFAULT_CT;
    const char* output = argc > 2 ? argv[2] : "minimal.png";
    volart::Context context;  // VOLART_DEVICE or the first GPU, else the CPU
    volart::Volume head = volart::Volume::FromHost(context, volart::ReadVolumeFile(input));
    volart::TransferFunction tf({{500, {0.9f, 0.6f, 0.5f}}, {1400, {1.0f, 1.0f, 0.95f}}},
                                {{500, 0.0f}, {800, 0.03f}, {1300, 0.0f}, {1500, 0.8f}});
    volart::DeviceTransferFunction table(context, tf);
    volart::Classify(head, table);  // opacity and colour channels, on the device
    volart::RenderSettings settings;
    settings.classification = volart::Classification::kPre;
    const auto camera = volart::Camera::Framing(head.WorldBounds(), 30.0f, 15.0f);
    volart::ImageBuffers images = volart::Render(head, nullptr, camera, settings);
    volart::WritePng(output, images);
    std::cout << "rendered on " << context.device().name << " -> " << output << "\n";
    return 0;
} catch (const std::exception& e) {
    std::cerr << "minimal_render: " << e.what() << "\n";
    return 1;
}
