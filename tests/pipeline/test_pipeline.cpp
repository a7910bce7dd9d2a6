// Whole pipelines on the device: the real CT head loaded, classified and rendered with no host
// transfer between passes (shown by the context's counters), and every example scene rendered.
#include <algorithm>
#include <cmath>

#include "tests/support/fixtures.hpp"
#include "volart/io.hpp"
#include "volart/model.hpp"
#include "volart/scene.hpp"

using namespace volart;

namespace {

std::filesystem::path SharedData(const char* name) {
    return std::filesystem::path(VOLART_DATA_DIR) / name;
}

double Coverage(const ImageBuffers& img) {
    const auto mask = img.Download(BufferKind::kMask);
    double hit = 0;
    for (float m : mask) hit += m;
    return hit / mask.size();
}

}  // namespace

TEST_CASE("load, classify and render the CT head with no host transfer between passes",
          "[pipeline]") {
    Context ctx("cpu");
    const HostVolume host = ReadNrrd(SharedData("cthead.nrrd")).volume;
    DeviceTransferFunction table(
        ctx, TransferFunction({{600, {0.9f, 0.6f, 0.5f}}, {1500, {1, 1, 1}}},
                              {{600, 0}, {800, 0.05f}, {1300, 0}, {1500, 0.9f}}));
    const TransferStats before = ctx.stats();
    Volume head = Volume::FromHost(ctx, host);
    const TransferStats uploaded = ctx.stats();
    CHECK(uploaded.bytes_up - before.bytes_up == host.data.size());  // int16 travels as int16

    Classify(head, table);
    RenderSettings s;
    s.width = s.height = 96;
    s.classification = Classification::kPre;
    const ImageBuffers img = Render(head, nullptr, Camera::Framing(head.WorldBounds(), 180, 0), s);
    RenderSettings iso = s;
    iso.mode = RenderMode::kIso;
    iso.iso = 1500;
    const ImageBuffers bone =
        Render(head, &table, Camera::Framing(head.WorldBounds(), 180, 0), iso);
    const TransferStats rendered = ctx.stats();
    // The renders upload only their parameter blocks (a few KiB in __constant buffers); no
    // volume or image data travels either way.
    CHECK(rendered.bytes_up - uploaded.bytes_up < 16 * 1024);
    CHECK(rendered.bytes_down == uploaded.bytes_down);
    CHECK(rendered.downloads == uploaded.downloads);
    CHECK(rendered.kernel_launches - uploaded.kernel_launches >= 3);  // classify, two renders, ...

    // Something head-sized was drawn: the skull covers a good part of the frame, not all of it.
    const double skin = Coverage(img), skull = Coverage(bone);
    INFO("coverage: skin " << skin << ", skull " << skull);
    CHECK(skin > 0.2);
    CHECK(skin < 0.9);
    CHECK(skull > 0.15);
    CHECK(skull < skin);
}

TEST_CASE("every example scene renders the volume it describes", "[slow]") {
    Context ctx("cpu");
    const std::filesystem::path dir = std::filesystem::path(VOLART_SOURCE_DIR) / "examples/scenes";
    int scenes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".json") continue;
        Scene scene = LoadScene(entry.path());
        scene.settings.width = scene.settings.height = 64;
        if (std::find(scene.settings.buffers.begin(), scene.settings.buffers.end(),
                      BufferKind::kMask) == scene.settings.buffers.end())
            scene.settings.buffers.push_back(BufferKind::kMask);  // for the coverage
        const TransferStats before = ctx.stats();
        const ImageBuffers img = RenderScene(ctx, scene);
        INFO(entry.path().filename().string());
        CHECK(ctx.stats().bytes_down == before.bytes_down);  // nothing came back to the host
        const double c = Coverage(img);
        CHECK(c > 0.05);
        CHECK(c < 0.95);
        ++scenes;
    }
    CHECK(scenes >= 3);
}

TEST_CASE("every example image stage parses", "[pipeline]") {
    const auto dir = std::filesystem::path(VOLART_SOURCE_DIR) / "examples/image_stages";
    int stages = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        INFO(entry.path().filename().string());
        CHECK(!LoadImageStage(entry.path()).passes.empty());
        ++stages;
    }
    CHECK(stages >= 1);
}

TEST_CASE("the default scene renders from the embedded description alone", "[pipeline]") {
    Context ctx("cpu");
    Scene scene = DefaultScene();
    scene.settings.width = scene.settings.height = 64;
    const ImageBuffers img = RenderScene(ctx, scene);
    CHECK(ctx.stats().bytes_down == 0);
    CHECK(Coverage(img) > 0.05);
    test::TempDir dir;
    const auto written = WriteSceneOutputs(scene, img, dir / "out");
    REQUIRE(written.size() == 2);
    for (const auto& p : written) CHECK(std::filesystem::file_size(p) > 100);
}
