// The OpenCL context of volart: one device, one in-order queue, the program cache, and counters of
// everything moved between host and device. Every pass of the library runs in a Context.
//
// Passes enqueue on the in-order queue and return without waiting, so a chain of passes runs on the
// device back to back; only an explicit download (or Finish) waits. TransferStats lets a caller
// (and the tests) prove that a chain of passes made no host round trip.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace volart {

struct DeviceInfo {
    std::string platform;
    std::string name;
    std::string vendor;
    std::string version;  // e.g. "OpenCL 1.2 PoCL ..."
    std::string type;     // "cpu", "gpu", "accelerator" or "other"
    std::uint64_t global_memory = 0;
    std::uint64_t max_allocation = 0;
    std::uint32_t compute_units = 0;
    std::size_t max_work_group_size = 0;
    std::uint32_t native_float_width = 1;  // floats in the device's native vector (16: AVX-512)
};

// Every OpenCL device of every platform. Throws Error naming the package to install when the system
// has no OpenCL platform at all.
std::vector<DeviceInfo> ListDevices();

struct TransferStats {
    std::uint64_t bytes_up = 0;    // host -> device
    std::uint64_t bytes_down = 0;  // device -> host
    std::uint64_t uploads = 0;
    std::uint64_t downloads = 0;
    std::uint64_t kernel_launches = 0;
};

class Context;

// Move-only owner of one device buffer.
class Buffer {
  public:
    Buffer();
    ~Buffer();
    Buffer(Buffer&&) noexcept;
    Buffer& operator=(Buffer&&) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    std::size_t bytes() const { return bytes_; }
    bool empty() const { return bytes_ == 0; }

    struct Impl;
    Impl* impl() const { return impl_.get(); }

  private:
    friend class Context;
    std::unique_ptr<Impl> impl_;
    std::size_t bytes_ = 0;
};

// Destroying a Context waits for its outstanding work. Keep Contexts out of static storage: at
// process exit the OpenCL driver's own statics may already be gone while queued work still runs.
class Context {
  public:
    // `selector` picks the device: "cpu", "gpu", or a substring of a device name
    // (case-insensitive). Empty means the VOLART_DEVICE environment variable, and if that is unset,
    // the first GPU, else the first CPU device. Throws Error when nothing matches (listing the
    // devices there are).
    explicit Context(const std::string& selector = {});
    ~Context();
    Context(Context&&) noexcept;
    Context& operator=(Context&&) noexcept;
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    const DeviceInfo& device() const;
    TransferStats stats() const;

    // Uninitialised device memory. Throws OpenCLError (naming "out of memory") when the device
    // cannot hold it, and InvalidArgument for 0 bytes, more than the device's largest allocation,
    // or a buffer that would take the context's buffers beyond its memory limit (the sizes named,
    // before the device does any work with it).
    Buffer Allocate(std::size_t bytes);
    // The same for a pass's temporaries: a buffer of `bytes` left by an earlier scratch buffer of
    // that size, if the context kept one, else a new one; its contents are undefined either way.
    // When a scratch buffer goes the context may keep it (up to a quarter of its memory limit),
    // still counted in memory_in_use, until an allocation needs the room.
    Buffer Scratch(std::size_t bytes);
    // The bytes of the context's buffers alive now (and of the scratch buffers it keeps), and the
    // most they may hold together: the device's global memory, or less (a service that shares the
    // device, a test of what happens when memory runs out). set_memory_limit throws
    // InvalidArgument for 0 or more than the device's global memory.
    std::uint64_t memory_in_use() const;
    std::uint64_t memory_limit() const;
    void set_memory_limit(std::uint64_t bytes);
    // The most memory_in_use has been since the context was made or reset_memory_peak was called
    // (what a pass or a chain of passes needed at once).
    std::uint64_t memory_peak() const;
    void reset_memory_peak();
    // A new buffer holding `bytes` of `data` (copied when the buffer is made, so it waits for
    // nothing enqueued before; parameter blocks between passes cost no synchronisation); counted as
    // an upload.
    Buffer Upload(const void* data, std::size_t bytes);
    // Writes `bytes` of `data` into `buffer` at `offset`; counted as an upload.
    void Write(Buffer& buffer, const void* data, std::size_t bytes, std::size_t offset = 0);
    // Blocking read of `bytes` from `buffer` at `offset`; counted as a download.
    void Download(const Buffer& buffer, void* data, std::size_t bytes,
                  std::size_t offset = 0) const;
    // Device-side copy and fill: no host transfer.
    Buffer Clone(const Buffer& buffer);
    void FillFloat(Buffer& buffer, float value);

    // Waits for every enqueued pass.
    void Finish() const;

    // The lanes of the CPU kernels' vector code (kernels/common/lanes.clh). filter_lanes: the
    // voxels of a row one work-item of the modelling filters handles (and the pixels of the image
    // passes); on CPU devices, from the device's native float width: 16 with AVX-512 and with AVX2
    // (measured faster than 8 there, docs/performance.md), 4 with SSE or NEON, where explicit
    // vectors beat PoCL's implicit vectoriser; 1 on other devices (GPUs) and where the width is
    // under 4. ray_lanes: the rays of the ray caster's packets, by default the same (16 with
    // AVX2 too: faster than 8 on a Zen 3, as fast on a Zen 1 but for many render filters). The
    // VOLART_FILTER_LANES environment variable (1, 4, 8 or 16) sets both when the context is made,
    // VOLART_RAY_LANES then the rays' alone. Any of these runs on any CPU device (the tests check
    // each); 1 picks the one-voxel (one-ray) kernels on any device. InvalidArgument for other
    // values.
    int filter_lanes() const;
    void set_filter_lanes(int lanes);
    int ray_lanes() const;
    void set_ray_lanes(int lanes);

    // Whether a FilterChain (chain.hpp) runs its point-wise steps as one kernel (true unless the
    // VOLART_FUSE_FILTERS environment variable is 0 when the context is made), or one filter at
    // a time: the same results, for comparison and for finding a fault.
    bool fuse_filters() const;
    void set_fuse_filters(bool fuse);

    struct Impl;
    Impl& impl() const { return *impl_; }

  private:
    // A device buffer of `bytes`, holding a copy of `data` unless it is null; the checks of
    // Allocate.
    Buffer MakeBuffer(std::size_t bytes, const void* data);

    std::unique_ptr<Impl> impl_;
};

}  // namespace volart
