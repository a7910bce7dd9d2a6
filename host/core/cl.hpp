// Internal: the raw OpenCL objects behind Context and Buffer, and the one way the rest of the
// library launches kernels (volart::detail::Kernel). Only host/core touches OpenCL API calls
// directly.
#pragma once

#define CL_HPP_TARGET_OPENCL_VERSION 120
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#define CL_HPP_ENABLE_EXCEPTIONS
#include <CL/opencl.hpp>
#include <array>
#include <atomic>
#include <cstdint>
#include <glm/glm.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "volart/context.hpp"
#include "volart/error.hpp"

namespace volart {

// The buffers that Context::Scratch buffers left, kept for the next scratch buffer of their size:
// a new buffer's pages are mapped and zeroed by the system when first touched, which at 2048 x 2048
// took the blur's 64 MB temporary as long as the blur itself (docs/performance.md). Kept buffers
// stay counted in the context's memory in use, at most a quarter of its limit, and are released
// when an allocation needs the room.
struct ScratchPool {
    static constexpr std::size_t kMaxKept = 8;
    std::mutex mutex;
    std::vector<cl::Buffer> kept;
    std::vector<std::size_t> kept_bytes;  // of each kept buffer
    std::uint64_t total = 0;              // of all kept buffers
    std::uint64_t max_total = 0;          // a quarter of the context's memory limit
};

struct Buffer::Impl {
    cl::Buffer buffer;
    // The context's count of the bytes its live buffers hold (Context::memory_in_use), which this
    // buffer leaves when it goes, unless it goes to `scratch` (a scratch buffer's pool).
    std::shared_ptr<std::atomic<std::uint64_t>> in_use;
    std::shared_ptr<ScratchPool> scratch;
    std::size_t bytes = 0;
    ~Impl() {
        if (scratch) {
            const std::lock_guard<std::mutex> lock(scratch->mutex);
            if (scratch->kept.size() < ScratchPool::kMaxKept &&
                scratch->total + bytes <= scratch->max_total) {
                scratch->kept.push_back(std::move(buffer));
                scratch->kept_bytes.push_back(bytes);
                scratch->total += bytes;
                return;
            }
        }
        if (in_use) *in_use -= bytes;
    }
};

struct Context::Impl {
    cl::Context context;
    cl::Device device;
    cl::CommandQueue queue;
    DeviceInfo info;
    TransferStats stats;
    int filter_lanes = 1;
    int ray_lanes = 1;
    bool fuse_filters = true;
    std::shared_ptr<std::atomic<std::uint64_t>> in_use =
        std::make_shared<std::atomic<std::uint64_t>>(0);
    std::uint64_t memory_limit = 0;  // the device's global memory unless set lower
    std::atomic<std::uint64_t> memory_peak{0};  // Context::memory_peak
    std::shared_ptr<ScratchPool> scratch = std::make_shared<ScratchPool>();
    // Releases the kept scratch buffers (their bytes leave in_use).
    void ReleaseScratch();
    // key: program name + '\n' + options + '\n' + generated code
    std::map<std::string, cl::Program> programs;
    std::map<std::string, cl::Kernel> kernels;  // key: program key + '\n' + entry point

    // The built program for embedded kernel `name` (kernels/<name>.cl) and `options`, built once.
    // `generated` is OpenCL C made at run time (e.g. from a user's expression), appended after the
    // embedded text (which declares what it calls); it is part of the cache key.
    const cl::Program& Program(const std::string& name, const std::string& options,
                               const std::string& generated = {});
};

namespace detail {

// The text of kernels/<name>.cl with its includes expanded; empty if there is no such kernel.
std::string_view EmbeddedKernelSource(std::string_view name);

// The vector lanes for a CPU device of native float width `width` (kernels/common/lanes.clh), for
// the filters (and image passes) and the ray packets alike: 16 from AVX2's 8 up, 4 for SSE and
// NEON, else 1. 16 rather than 8 on AVX2 (docs/performance.md, "Lanes" and "Ray packets"): on the
// Zen 1 EPYC measured, 16 lanes beat 8 in every modelling filter and the noise (the work of a loop
// iteration hides the latency of its gathers) and matched 8 in plain DVR and iso; on a Zen 3 EPYC
// 16 ray lanes rendered 8-17 % faster than 8 except with many render filters (equal there; 14-18 %
// slower on Zen 1, whose 256-bit operations are two halves).
constexpr int LanesOfWidth(int width) { return width >= 8 ? 16 : width >= 4 ? 4 : 1; }

// Rethrows the cl::Error in flight as OpenCLError (call `what`), or any other exception unchanged.
[[noreturn]] void RethrowAsVolartError();

// One kernel entry point of an embedded program, with its arguments bound by one variadic call:
//   Kernel(ctx, "model/lookup", "lookup_classify").Args(geo, lut, n).Launch1D(n);
class Kernel {
  public:
    Kernel(Context& context, const std::string& program, const std::string& entry,
           const std::string& options = {}, const std::string& generated = {});

    // Binds the next arguments in order; several calls append.
    template <class... A>
    Kernel& Args(const A&... args) {
        (SetArg(next_arg_++, args), ...);
        return *this;
    }

    // Global sizes are rounded up to multiples of the local size: every kernel has a bounds guard.
    void Launch1D(std::size_t n, std::size_t local = 64);
    void Launch2D(std::size_t width, std::size_t height, std::size_t local_x = 8,
                  std::size_t local_y = 8);
    void Launch3D(glm::ivec3 size, glm::ivec3 local = {16, 4, 1});
    // Work-groups along whole rows (up to 256 voxels) for kernels that map one work-item to one
    // voxel: PoCL runs a work-group as loops over its work-items and LLVM fully unrolls a
    // 16-iteration x loop before the loop vectoriser sees it, which then vectorises the y loop
    // across rows with gathers (docs/performance.md, "Modelling filters").
    static constexpr glm::ivec3 kRowGroup{256, 1, 1};
    // A kernel written for `lanes` voxels of a row per work-item (kernels/common/lanes.clh) over
    // a grid of `size`: whole-row groups at one lane, groups of 256 voxels (256 / lanes
    // work-items) above; `rows` rows a work-item (FOR_TARGET_ROWS in kernels/common/control.clh).
    void LaunchRows(glm::ivec3 size, int lanes, int rows = 1);

  private:
    void SetArg(cl_uint index, const Buffer& buffer);
    template <class T>
    void SetArg(cl_uint index, const T& value) {
        static_assert(std::is_trivially_copyable_v<T>, "kernel arguments are plain values");
        SetRaw(index, sizeof(T), &value);
    }
    void SetRaw(cl_uint index, std::size_t bytes, const void* value);
    void Launch(int dims, std::array<std::size_t, 3> global, std::array<std::size_t, 3> local);

    Context& context_;
    cl::Kernel kernel_;
    std::string name_;
    cl_uint next_arg_ = 0;
};

}  // namespace detail
}  // namespace volart

namespace volart::detail {

inline cl_float4 Float4(glm::vec3 v, float w = 0.0f) { return cl_float4{{v.x, v.y, v.z, w}}; }
inline cl_float4 Float4(glm::vec4 v) { return cl_float4{{v.x, v.y, v.z, v.w}}; }
inline cl_int4 Int4(glm::ivec3 v) { return cl_int4{{v.x, v.y, v.z, 0}}; }

// The three rows of the affine part of `m` (glm is column-major: m[column][row]).
inline std::array<cl_float4, 3> AffineRows(const glm::mat4& m) {
    std::array<cl_float4, 3> rows;
    for (int r = 0; r < 3; ++r) rows[r] = cl_float4{{m[0][r], m[1][r], m[2][r], m[3][r]}};
    return rows;
}

// Rows of the map taking an index-space gradient to a world-space gradient: the transpose of the
// linear part of world -> index.
inline std::array<cl_float4, 3> GradientToWorldRows(const glm::mat4& world_to_index) {
    std::array<cl_float4, 3> rows;
    for (int r = 0; r < 3; ++r) {
        rows[r] = cl_float4{{world_to_index[r][0], world_to_index[r][1], world_to_index[r][2], 0}};
    }
    return rows;
}

}  // namespace volart::detail
