// Shared test fixtures: the device context (PoCL's CPU device unless VOLART_DEVICE says otherwise),
// a fresh random seed per run (printed, and fixed by VOLART_TEST_SEED to replay a failure), and
// temporary folders.
#pragma once

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "tests/support/test_end_hook.hpp"
#include "volart/context.hpp"

namespace volart::test {

inline Context& TestContext() {
    static Context context(std::getenv("VOLART_DEVICE") ? "" : "cpu");
    g_after_test_case = [] { TestContext().Finish(); };
    return context;
}

// A new seed on every run unless VOLART_TEST_SEED is set; the test log shows it.
inline std::uint32_t FreshSeed() {
    if (const char* s = std::getenv("VOLART_TEST_SEED")) return std::uint32_t(std::stoul(s));
    return std::random_device{}();
}

#define VOLART_SEEDED_RNG(rng)                                          \
    const std::uint32_t rng##_seed = ::volart::test::FreshSeed();       \
    INFO("random seed (replay with VOLART_TEST_SEED): " << rng##_seed); \
    std::mt19937 rng(rng##_seed)

// A fresh empty folder under the system temp folder, removed when the object goes.
class TempDir {
  public:
    TempDir() {
        const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
        path_ = std::filesystem::temp_directory_path() /
                ("volart-test-" + std::to_string(stamp) + "-" + std::to_string(std::rand()));
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  private:
    std::filesystem::path path_;
};

}  // namespace volart::test
