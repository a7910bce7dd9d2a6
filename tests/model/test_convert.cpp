// Volume::FromHost: every voxel type converted to float on the device, against static_cast.
#include <cstring>
#include <limits>

#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/volume.hpp"

using namespace volart;

namespace {

template <class T>
HostVolume RandomVolume(VoxelType type, glm::ivec3 size, std::mt19937& rng) {
    HostVolume h;
    h.type = type;
    h.geometry.size = size;
    const std::size_t n = h.geometry.VoxelCount();
    std::vector<T> values(n);
    if constexpr (std::is_floating_point_v<T>) {
        std::uniform_real_distribution<T> d(T(-3e4), T(3e4));
        for (auto& v : values) v = d(rng);
    } else {
        std::uniform_int_distribution<long long> d(std::numeric_limits<T>::min(),
                                                   std::numeric_limits<T>::max());
        for (auto& v : values) v = T(d(rng));
        values[0] = std::numeric_limits<T>::min();  // the extremes are edge cases
        values[n - 1] = std::numeric_limits<T>::max();
    }
    h.data.resize(n * sizeof(T));
    std::memcpy(h.data.data(), values.data(), h.data.size());
    return h;
}

template <class T>
void CheckType(VoxelType type) {
    VOLART_SEEDED_RNG(rng);
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(17, 5, 3), glm::ivec3(64, 33, 7)}) {
        const HostVolume h = RandomVolume<T>(type, size, rng);
        Volume v = Volume::FromHost(test::TestContext(), h);
        std::vector<float> want(h.geometry.VoxelCount());
        const T* src = reinterpret_cast<const T*>(h.data.data());
        for (std::size_t i = 0; i < want.size(); ++i) want[i] = static_cast<float>(src[i]);
        INFO("type " << VoxelTypeName(type) << ", size " << size.x << "x" << size.y << "x"
                     << size.z);
        // Integer to float conversion rounds to nearest on both sides: exact agreement.
        VOLART_CHECK_CLOSE(v.Download("geo"), want, test::Tolerance{});
    }
}

}  // namespace

TEST_CASE("FromHost converts every voxel type to float on the device", "[kernel]") {
    CheckType<std::int8_t>(VoxelType::kInt8);
    CheckType<std::uint8_t>(VoxelType::kUInt8);
    CheckType<std::int16_t>(VoxelType::kInt16);
    CheckType<std::uint16_t>(VoxelType::kUInt16);
    CheckType<std::int32_t>(VoxelType::kInt32);
    CheckType<std::uint32_t>(VoxelType::kUInt32);
    CheckType<float>(VoxelType::kFloat);
    CheckType<double>(VoxelType::kDouble);
}

TEST_CASE("FromHost rejects data that does not match its geometry", "[error]") {
    HostVolume h;
    h.type = VoxelType::kInt16;
    h.geometry.size = {4, 4, 4};
    h.data.resize(4 * 4 * 4 * 2 - 1);
    CHECK_THROWS_AS(Volume::FromHost(test::TestContext(), h), InvalidArgument);
    h.geometry.size = {0, 4, 4};
    h.data.clear();
    CHECK_THROWS_AS(Volume::FromHost(test::TestContext(), h), InvalidArgument);
    h.geometry.size = {4, 4, 4};
    h.geometry.spacing = {1, -1, 1};
    h.data.resize(4 * 4 * 4 * 2);
    CHECK_THROWS_AS(Volume::FromHost(test::TestContext(), h), InvalidArgument);
}

TEST_CASE("a missing channel names the channels there are", "[error]") {
    Volume v(test::TestContext(), VolumeGeometry{});
    v.AddChannel("geo");
    REQUIRE_THROWS_WITH(v.channel("opacity"),
                        Catch::Matchers::Contains("no channel 'opacity' (channels: geo)"));
    // The downloads look the channel up before they allocate host memory.
    CHECK_THROWS_WITH(v.Download("opacity"), Catch::Matchers::Contains("no channel 'opacity'"));
    CHECK_THROWS_WITH(v.DownloadHost("opacity"), Catch::Matchers::Contains("no channel 'opacity'"));
}
