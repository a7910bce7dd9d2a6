// Context: device choice, transfers and their counters, the program cache, kernel build errors and
// launches over sizes that are not multiples of the work-group size.
#include <cstdlib>
#include <numeric>

#include "host/core/cl.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"
#include "volart/render.hpp"

using namespace volart;
using Catch::Matchers::Contains;

TEST_CASE("devices are listed and the CPU device can be chosen", "[kernel]") {
    const auto devices = ListDevices();
    REQUIRE_FALSE(devices.empty());
    Context cpu("cpu");
    CHECK(cpu.device().type == "cpu");
    CHECK_FALSE(cpu.device().name.empty());
    // A substring of the name (any case) picks the same device.
    std::string part = cpu.device().name.substr(0, 6);
    for (auto& c : part) c = char(std::toupper(static_cast<unsigned char>(c)));
    CHECK(Context(part).device().name == cpu.device().name);
}

TEST_CASE("VOLART_DEVICE chooses the device and a bad selector names the devices", "[error]") {
    ::setenv("VOLART_DEVICE", "no-such-device-anywhere", 1);
    REQUIRE_THROWS_MATCHES(Context(), Error, Catch::Matchers::Predicate<Error>([](const Error& e) {
                               const std::string m = e.what();
                               return m.find("no-such-device-anywhere") != std::string::npos &&
                                      m.find("VOLART_DEVICE") != std::string::npos &&
                                      m.find("devices present") != std::string::npos;
                           }));
    ::setenv("VOLART_DEVICE", "cpu", 1);
    CHECK(Context().device().type == "cpu");
    ::unsetenv("VOLART_DEVICE");
    REQUIRE_THROWS_WITH(Context("gpu-that-is-not-here"), Contains("the device argument"));
}

TEST_CASE(
    "VOLART_FILTER_LANES sets the lanes, VOLART_RAY_LANES the rays' alone, and other "
    "values are errors naming them",
    "[error]") {
    // The variables may be set for the whole run (the lanes1 suite): restore them afterwards.
    const char* names[2] = {"VOLART_FILTER_LANES", "VOLART_RAY_LANES"};
    std::string saved[2];
    bool was_set[2];
    for (int i = 0; i < 2; ++i) {
        const char* outer = std::getenv(names[i]);
        was_set[i] = outer != nullptr;
        saved[i] = outer ? outer : "";
        ::unsetenv(names[i]);
    }
    {
        // Unset: from the CPU device's float width (filters and rays 16 with AVX-512 and AVX2, 4
        // with SSE or NEON).
        const Context plain("cpu");
        const int width = plain.device().native_float_width;
        CHECK(plain.filter_lanes() == (width >= 8 ? 16 : width >= 4 ? 4 : 1));
        CHECK(plain.ray_lanes() == plain.filter_lanes());
    }
    for (const char* lanes : {"1", "4", "8", "16"}) {
        ::setenv("VOLART_FILTER_LANES", lanes, 1);
        const Context both("cpu");
        CHECK(both.filter_lanes() == std::stoi(lanes));
        CHECK(both.ray_lanes() == std::stoi(lanes));
        ::setenv("VOLART_RAY_LANES", "4", 1);
        const Context rays("cpu");
        CHECK(rays.filter_lanes() == std::stoi(lanes));
        CHECK(rays.ray_lanes() == 4);
        ::unsetenv("VOLART_RAY_LANES");
    }
    ::unsetenv("VOLART_FILTER_LANES");
    for (const char* name : names) {
        for (const char* lanes : {"2", "32", "8x", ""}) {
            ::setenv(name, lanes, 1);
            CHECK_THROWS_WITH(Context("cpu"),
                              Contains(std::string(name) + " is '" + std::string(lanes) +
                                       "', want 1, 4, 8 or 16"));
        }
        ::unsetenv(name);
    }
    Context ctx("cpu");
    CHECK_THROWS_WITH(ctx.set_ray_lanes(2), Contains("ray lanes: 2, want 1, 4, 8 or 16"));
    ctx.set_ray_lanes(16);
    CHECK(ctx.ray_lanes() == 16);
    for (int i = 0; i < 2; ++i) {
        if (was_set[i]) ::setenv(names[i], saved[i].c_str(), 1);
    }
}

TEST_CASE("VOLART_FUSE_FILTERS turns fused filter chains off, and other values are errors",
          "[error]") {
    const char* outer = std::getenv("VOLART_FUSE_FILTERS");
    const std::string saved = outer ? outer : "";
    ::unsetenv("VOLART_FUSE_FILTERS");
    CHECK(Context("cpu").fuse_filters());
    for (const char* fuse : {"0", "1"}) {
        ::setenv("VOLART_FUSE_FILTERS", fuse, 1);
        CHECK(Context("cpu").fuse_filters() == (fuse[0] == '1'));
    }
    for (const char* fuse : {"2", "yes", ""}) {
        ::setenv("VOLART_FUSE_FILTERS", fuse, 1);
        CHECK_THROWS_WITH(Context("cpu"), Contains("VOLART_FUSE_FILTERS is '" + std::string(fuse) +
                                                   "', want 0 or 1"));
    }
    if (outer)
        ::setenv("VOLART_FUSE_FILTERS", saved.c_str(), 1);
    else
        ::unsetenv("VOLART_FUSE_FILTERS");
}

TEST_CASE("uploads and downloads round-trip and are counted", "[kernel]") {
    Context& ctx = test::TestContext();
    VOLART_SEEDED_RNG(rng);
    std::vector<float> data(1000 + rng() % 1000);
    std::uniform_real_distribution<float> u(-1e6f, 1e6f);
    for (auto& v : data) v = u(rng);
    const TransferStats before = ctx.stats();
    Buffer b = ctx.Upload(data.data(), data.size() * sizeof(float));
    Buffer copy = ctx.Clone(b);  // device-side: not a transfer
    std::vector<float> back(data.size());
    ctx.Download(copy, back.data(), back.size() * sizeof(float));
    const TransferStats after = ctx.stats();
    VOLART_CHECK_CLOSE(back, data, test::Tolerance{});
    CHECK(after.bytes_up - before.bytes_up == data.size() * sizeof(float));
    CHECK(after.bytes_down - before.bytes_down == data.size() * sizeof(float));
    CHECK(after.uploads - before.uploads == 1);
    CHECK(after.downloads - before.downloads == 1);

    ctx.FillFloat(copy, 2.5f);
    ctx.Download(copy, back.data(), back.size() * sizeof(float));
    VOLART_CHECK_CLOSE(back, std::vector<float>(data.size(), 2.5f), test::Tolerance{});
}

TEST_CASE("impossible allocations and transfers are clear errors", "[error]") {
    Context& ctx = test::TestContext();
    CHECK_THROWS_AS(ctx.Allocate(0), InvalidArgument);
    REQUIRE_THROWS_WITH(ctx.Allocate(ctx.device().max_allocation + 1),
                        Contains("exceeds the largest buffer"));
    Buffer b = ctx.Allocate(16);
    float four[4] = {};
    float eight[8] = {};
    CHECK_NOTHROW(ctx.Write(b, four, sizeof four));
    CHECK_THROWS_AS(ctx.Write(b, eight, sizeof eight), InvalidArgument);
    CHECK_THROWS_AS(ctx.Download(b, eight, sizeof eight), InvalidArgument);
}

TEST_CASE("buffers beyond the memory limit are refused before any work, naming the sizes",
          "[error]") {
    Context ctx(std::getenv("VOLART_DEVICE") ? "" : "cpu");
    CHECK(ctx.memory_limit() == ctx.device().global_memory);
    CHECK_THROWS_AS(ctx.set_memory_limit(0), InvalidArgument);
    CHECK_THROWS_AS(ctx.set_memory_limit(ctx.device().global_memory + 1), InvalidArgument);
    const std::uint64_t mib = 1 << 20;
    ctx.set_memory_limit(100 * mib);
    CHECK(ctx.memory_in_use() == 0);
    {
        Buffer a = ctx.Allocate(40 * mib);
        Buffer b = ctx.Clone(a);
        CHECK(ctx.memory_in_use() == 80 * mib);
    }
    CHECK(ctx.memory_in_use() == 0);  // released with the buffers
    {
        Buffer a = ctx.Allocate(40 * mib);
        CHECK_THROWS_WITH(ctx.Allocate(70 * mib),
                          Contains("70 MiB more would make 110 MiB of buffers") &&
                              Contains("beyond the context's memory limit (100 MiB)"));
        CHECK(ctx.memory_in_use() == 40 * mib);  // the refused one is not counted
    }
    // A volume too large for the limit, and a render whose image buffers would pass it.
    VolumeGeometry g;
    g.size = {300, 300, 300};  // 103 MiB
    Volume big(ctx, g);
    CHECK_THROWS_WITH(Generate(big, Procedure{}), Contains("beyond the context's memory limit"));
    g.size = {16, 16, 16};
    Volume small(ctx, g);
    Generate(small, Procedure{});
    RenderSettings s;
    s.mode = RenderMode::kMip;
    s.width = s.height = 4096;  // the colour alone is 256 MiB
    CHECK_THROWS_WITH(Render(small, nullptr, Camera::Framing(small.WorldBounds(), 0.0f, 0.0f), s),
                      Contains("MiB more would make"));
    CHECK(ctx.memory_in_use() < 100 * mib);
}

TEST_CASE("scratch buffers are kept for the next of their size, and make room when needed",
          "[error]") {
    Context ctx(std::getenv("VOLART_DEVICE") ? "" : "cpu");
    const std::uint64_t mib = 1 << 20;
    ctx.set_memory_limit(100 * mib);  // keeps at most 25 MiB
    std::vector<float> marks(20 * mib / sizeof(float));
    for (std::size_t i = 0; i < marks.size(); ++i) marks[i] = float(i % 1000);
    {
        Buffer a = ctx.Scratch(20 * mib);
        ctx.Write(a, marks.data(), 20 * mib);
    }
    CHECK(ctx.memory_in_use() == 20 * mib);  // kept, and counted
    {
        Buffer a = ctx.Scratch(20 * mib);  // the kept one: its contents show it
        CHECK(ctx.memory_in_use() == 20 * mib);
        std::vector<float> back(marks.size());
        ctx.Download(a, back.data(), 20 * mib);
        CHECK(back == marks);
        Buffer b = ctx.Scratch(20 * mib);  // none kept now: a new one
        CHECK(ctx.memory_in_use() == 40 * mib);
    }
    CHECK(ctx.memory_in_use() == 20 * mib);  // one kept; two would pass a quarter of the limit
    {
        Buffer c = ctx.Scratch(4 * mib);  // another size: a new one, kept beside the other
    }
    CHECK(ctx.memory_in_use() == 24 * mib);
    {
        // An allocation that needs the room releases what is kept.
        Buffer big = ctx.Allocate(90 * mib);
        CHECK(ctx.memory_in_use() == 90 * mib);
    }
    CHECK(ctx.memory_in_use() == 0);
    // A lower limit releases what is kept.
    { Buffer a = ctx.Scratch(mib); }
    CHECK(ctx.memory_in_use() == mib);
    ctx.set_memory_limit(50 * mib);
    CHECK(ctx.memory_in_use() == 0);
}

TEST_CASE("a kernel that fails to build reports program, device, options and log", "[error]") {
    Context& ctx = test::TestContext();
    try {
        detail::Kernel(ctx, "model/convert", "convert_to_float", "-DSRC_T=not_a_type");
        FAIL("the build should have failed");
    } catch (const BuildError& e) {
        const std::string m = e.what();
        CHECK_THAT(m, Contains("model/convert.cl"));
        CHECK_THAT(m, Contains(ctx.device().name));
        CHECK_THAT(m, Contains("-DSRC_T=not_a_type"));
        CHECK_THAT(e.log(), Contains("not_a_type"));
    }
    REQUIRE_THROWS_WITH(detail::Kernel(ctx, "model/no_such_pass", "x"),
                        Contains("no embedded OpenCL kernel named 'model/no_such_pass'"));
    REQUIRE_THROWS_AS(detail::Kernel(ctx, "model/convert", "no_such_entry", "-DSRC_T=uchar"),
                      OpenCLError);
}

TEST_CASE("programs are built once per source and options", "[kernel]") {
    Context ctx("cpu");
    const auto count = [&] { return ctx.impl().programs.size(); };
    detail::Kernel(ctx, "model/convert", "convert_to_float", "-DSRC_T=uchar");
    detail::Kernel(ctx, "model/convert", "convert_to_float", "-DSRC_T=uchar");
    CHECK(count() == 1);
    detail::Kernel(ctx, "model/convert", "convert_to_float", "-DSRC_T=short");
    CHECK(count() == 2);
}

TEST_CASE("launches cover sizes that are not multiples of the work-group size", "[kernel]") {
    Context& ctx = test::TestContext();
    for (std::size_t n :
         {std::size_t(1), std::size_t(255), std::size_t(257), std::size_t(100003)}) {
        std::vector<unsigned char> src(n);
        std::iota(src.begin(), src.end(), 0);
        Buffer in = ctx.Upload(src.data(), n);
        Buffer out = ctx.Allocate((n + 1) * sizeof(float));
        ctx.FillFloat(out, -1.0f);  // the element past the end must stay untouched
        detail::Kernel(ctx, "model/convert", "convert_to_float", "-DSRC_T=uchar")
            .Args(in, out, cl_ulong(n))
            .Launch1D(n, 256);
        std::vector<float> got(n + 1);
        ctx.Download(out, got.data(), got.size() * sizeof(float));
        std::vector<float> want(src.begin(), src.end());
        want.push_back(-1.0f);
        VOLART_CHECK_CLOSE(got, want, test::Tolerance{});
    }
}
