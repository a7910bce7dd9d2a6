// Device choice, buffers, transfers with their counters, the program cache and kernel launches.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <sstream>

#include "host/core/cl.hpp"

namespace volart {
namespace {

bool IsLanes(int lanes) { return lanes == 1 || lanes == 4 || lanes == 8 || lanes == 16; }

// The lanes an environment variable sets (1, 4, 8 or 16), 0 when it is unset.
int LanesFromEnvironment(const char* name) {
    const char* env = std::getenv(name);
    if (env == nullptr) return 0;
    const std::string lanes = env;
    if (lanes != "1" && lanes != "4" && lanes != "8" && lanes != "16")
        throw InvalidArgument(std::string(name) + " is '" + lanes + "', want 1, 4, 8 or 16");
    return std::stoi(lanes);
}

std::string Lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

std::string TypeName(cl_device_type type) {
    if (type & CL_DEVICE_TYPE_GPU) return "gpu";
    if (type & CL_DEVICE_TYPE_CPU) return "cpu";
    if (type & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
    return "other";
}

std::string Trim(std::string s) {
    while (!s.empty() && (s.back() == '\0' || std::isspace((unsigned char)s.back()))) s.pop_back();
    return s;
}

DeviceInfo Describe(const cl::Platform& platform, const cl::Device& device) {
    DeviceInfo info;
    info.platform = Trim(platform.getInfo<CL_PLATFORM_NAME>());
    info.name = Trim(device.getInfo<CL_DEVICE_NAME>());
    info.vendor = Trim(device.getInfo<CL_DEVICE_VENDOR>());
    info.version = Trim(device.getInfo<CL_DEVICE_VERSION>());
    info.type = TypeName(device.getInfo<CL_DEVICE_TYPE>());
    info.global_memory = device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
    info.max_allocation = device.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
    info.compute_units = device.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
    info.max_work_group_size = device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
    info.native_float_width = device.getInfo<CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT>();
    return info;
}

struct Candidate {
    cl::Platform platform;
    cl::Device device;
    DeviceInfo info;
};

std::vector<Candidate> AllDevices() {
    std::vector<cl::Platform> platforms;
    try {
        cl::Platform::get(&platforms);
    } catch (const cl::Error& e) {
        if (e.err() != CL_PLATFORM_NOT_FOUND_KHR) detail::RethrowAsVolartError();
    }
    if (platforms.empty()) {
        throw Error(
            "No OpenCL platform found: install an OpenCL driver (ICD), for the CPU the Debian "
            "package 'pocl-opencl-icd' (apt-get install pocl-opencl-icd)");
    }
    std::vector<Candidate> all;
    for (const auto& p : platforms) {
        std::vector<cl::Device> devices;
        try {
            p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
        } catch (const cl::Error&) {
            continue;  // a platform with no device reports CL_DEVICE_NOT_FOUND
        }
        for (const auto& d : devices) all.push_back({p, d, Describe(p, d)});
    }
    if (all.empty()) {
        throw Error(
            "OpenCL platforms were found but none has a device: install a driver such as "
            "'pocl-opencl-icd'");
    }
    return all;
}

Candidate Choose(const std::string& selector_arg) {
    std::string selector = selector_arg;
    if (selector.empty()) {
        if (const char* env = std::getenv("VOLART_DEVICE")) selector = env;
    }
    auto all = AllDevices();
    const std::string want = Lower(selector);
    auto pick = [&](auto pred) -> const Candidate* {
        for (const auto& c : all)
            if (pred(c)) return &c;
        return nullptr;
    };
    const Candidate* chosen = nullptr;
    if (want.empty()) {
        chosen = pick([](const Candidate& c) { return c.info.type == "gpu"; });
        if (!chosen) chosen = pick([](const Candidate& c) { return c.info.type == "cpu"; });
        if (!chosen) chosen = &all.front();
    } else if (want == "cpu" || want == "gpu") {
        chosen = pick([&](const Candidate& c) { return c.info.type == want; });
    } else {
        chosen = pick([&](const Candidate& c) {
            return Lower(c.info.name).find(want) != std::string::npos ||
                   Lower(c.info.platform).find(want) != std::string::npos;
        });
    }
    if (!chosen) {
        std::ostringstream s;
        s << "No OpenCL device matches '" << selector << "' (from "
          << (selector_arg.empty() ? "VOLART_DEVICE" : "the device argument")
          << "); devices present:";
        for (const auto& c : all)
            s << "\n  [" << c.info.type << "] " << c.info.name << " (" << c.info.platform << ")";
        throw Error(s.str());
    }
    return *chosen;
}

}  // namespace

namespace detail {

[[noreturn]] void RethrowAsVolartError() {
    try {
        throw;
    } catch (const cl::Error& e) {
        throw OpenCLError(e.what(), e.err());
    }
}

}  // namespace detail

std::vector<DeviceInfo> ListDevices() {
    try {
        std::vector<DeviceInfo> out;
        for (auto& c : AllDevices()) out.push_back(c.info);
        return out;
    } catch (const cl::Error&) {
        detail::RethrowAsVolartError();
    }
}

Buffer::Buffer() = default;
Buffer::~Buffer() = default;
Buffer::Buffer(Buffer&& other) noexcept
    : impl_(std::move(other.impl_)), bytes_(std::exchange(other.bytes_, 0)) {}
Buffer& Buffer::operator=(Buffer&& other) noexcept {
    impl_ = std::move(other.impl_);
    bytes_ = std::exchange(other.bytes_, 0);
    return *this;
}

Context::Context(const std::string& selector) : impl_(std::make_unique<Impl>()) {
    try {
        Candidate c = Choose(selector);
        impl_->device = c.device;
        impl_->info = c.info;
        impl_->memory_limit = c.info.global_memory;
        impl_->scratch->max_total = impl_->memory_limit / 4;
        const bool cpu = c.info.type == "cpu";
        impl_->filter_lanes = cpu ? detail::LanesOfWidth(c.info.native_float_width) : 1;
        impl_->ray_lanes = cpu ? detail::LanesOfWidth(c.info.native_float_width) : 1;
        if (const int lanes = LanesFromEnvironment("VOLART_FILTER_LANES")) {
            impl_->filter_lanes = lanes;
            impl_->ray_lanes = lanes;
        }
        if (const int lanes = LanesFromEnvironment("VOLART_RAY_LANES")) impl_->ray_lanes = lanes;
        if (const char* env = std::getenv("VOLART_FUSE_FILTERS")) {
            const std::string fuse = env;
            if (fuse != "0" && fuse != "1")
                throw InvalidArgument("VOLART_FUSE_FILTERS is '" + fuse + "', want 0 or 1");
            impl_->fuse_filters = fuse == "1";
        }
        impl_->context = cl::Context(c.device);
        impl_->queue = cl::CommandQueue(impl_->context, c.device);
    } catch (const cl::Error&) {
        detail::RethrowAsVolartError();
    }
}

Context::~Context() {
    // Outstanding work may still read buffers owned elsewhere; never throw from here.
    if (impl_) {
        try {
            impl_->queue.finish();
        } catch (...) {
        }
        impl_->ReleaseScratch();
        const std::lock_guard<std::mutex> lock(impl_->scratch->mutex);
        impl_->scratch->max_total = 0;  // scratch buffers that outlive the context are not kept
    }
}

void Context::Impl::ReleaseScratch() {
    const std::lock_guard<std::mutex> lock(scratch->mutex);
    *in_use -= scratch->total;
    scratch->kept.clear();
    scratch->kept_bytes.clear();
    scratch->total = 0;
}
Context::Context(Context&&) noexcept = default;
Context& Context::operator=(Context&&) noexcept = default;

const DeviceInfo& Context::device() const { return impl_->info; }
TransferStats Context::stats() const { return impl_->stats; }

int Context::filter_lanes() const { return impl_->filter_lanes; }

void Context::set_filter_lanes(int lanes) {
    if (!IsLanes(lanes))
        throw InvalidArgument("filter lanes: " + std::to_string(lanes) + ", want 1, 4, 8 or 16");
    impl_->filter_lanes = lanes;
}

int Context::ray_lanes() const { return impl_->ray_lanes; }

void Context::set_ray_lanes(int lanes) {
    if (!IsLanes(lanes))
        throw InvalidArgument("ray lanes: " + std::to_string(lanes) + ", want 1, 4, 8 or 16");
    impl_->ray_lanes = lanes;
}

std::uint64_t Context::memory_peak() const { return impl_->memory_peak; }
void Context::reset_memory_peak() { impl_->memory_peak = impl_->in_use->load(); }

bool Context::fuse_filters() const { return impl_->fuse_filters; }
void Context::set_fuse_filters(bool fuse) { impl_->fuse_filters = fuse; }

std::uint64_t Context::memory_in_use() const { return *impl_->in_use; }
std::uint64_t Context::memory_limit() const { return impl_->memory_limit; }

void Context::set_memory_limit(std::uint64_t bytes) {
    if (bytes == 0 || bytes > impl_->info.global_memory) {
        throw InvalidArgument("memory limit: " + std::to_string(bytes >> 20) +
                              " MiB, want more than 0 and at most device '" + impl_->info.name +
                              "''s global memory (" +
                              std::to_string(impl_->info.global_memory >> 20) + " MiB)");
    }
    impl_->memory_limit = bytes;
    impl_->ReleaseScratch();
    const std::lock_guard<std::mutex> lock(impl_->scratch->mutex);
    impl_->scratch->max_total = bytes / 4;
}

Buffer Context::Allocate(std::size_t bytes) { return MakeBuffer(bytes, nullptr); }

Buffer Context::Scratch(std::size_t bytes) {
    ScratchPool& pool = *impl_->scratch;
    Buffer b;
    {
        const std::lock_guard<std::mutex> lock(pool.mutex);
        for (std::size_t k = 0; k < pool.kept.size(); ++k) {
            if (pool.kept_bytes[k] != bytes) continue;
            b.impl_ = std::make_unique<Buffer::Impl>();
            b.impl_->buffer = std::move(pool.kept[k]);
            pool.kept.erase(pool.kept.begin() + std::ptrdiff_t(k));
            pool.kept_bytes.erase(pool.kept_bytes.begin() + std::ptrdiff_t(k));
            pool.total -= bytes;
            b.impl_->in_use = impl_->in_use;  // still counted
            b.impl_->bytes = bytes;
            b.bytes_ = bytes;
            break;
        }
    }
    if (b.empty()) b = MakeBuffer(bytes, nullptr);
    b.impl_->scratch = impl_->scratch;
    return b;
}

Buffer Context::MakeBuffer(std::size_t bytes, const void* data) {
    if (bytes == 0) throw InvalidArgument("Context::Allocate: a buffer of 0 bytes");
    if (bytes > impl_->info.max_allocation) {
        throw InvalidArgument("Context::Allocate: " + std::to_string(bytes >> 20) +
                              " MiB exceeds the largest buffer device '" + impl_->info.name +
                              "' can allocate (" +
                              std::to_string(impl_->info.max_allocation >> 20) + " MiB)");
    }
    // Counted before the driver allocates (many allocate lazily, and fail only at first use).
    std::uint64_t in_use = impl_->in_use->fetch_add(bytes) + bytes;
    if (in_use > impl_->memory_limit) {  // the kept scratch buffers make room first
        impl_->ReleaseScratch();
        in_use = *impl_->in_use;
    }
    if (in_use > impl_->memory_limit) {
        *impl_->in_use -= bytes;
        const bool device_limit = impl_->memory_limit == impl_->info.global_memory;
        throw InvalidArgument(
            "Context::Allocate: " + std::to_string(bytes >> 20) + " MiB more would make " +
            std::to_string(in_use >> 20) + " MiB of buffers on device '" + impl_->info.name +
            "', beyond " + (device_limit ? "its global memory (" : "the context's memory limit (") +
            std::to_string(impl_->memory_limit >> 20) + " MiB)");
    }
    for (std::uint64_t peak = impl_->memory_peak; peak < in_use;)
        if (impl_->memory_peak.compare_exchange_weak(peak, in_use)) break;
    Buffer b;
    b.impl_ = std::make_unique<Buffer::Impl>();
    b.impl_->in_use = impl_->in_use;
    b.impl_->bytes = bytes;
    b.bytes_ = bytes;
    for (bool retried = false;; retried = true) {
        try {
            b.impl_->buffer =
                cl::Buffer(impl_->context, CL_MEM_READ_WRITE | (data ? CL_MEM_COPY_HOST_PTR : 0),
                           bytes, const_cast<void*>(data));
            return b;
        } catch (const cl::Error&) {
            // The device's memory may be short of its limit (other programs use it): the kept
            // scratch buffers go before the failure is reported.
            bool kept = false;
            {
                const std::lock_guard<std::mutex> lock(impl_->scratch->mutex);
                kept = impl_->scratch->total > 0;
            }
            if (retried || !kept) detail::RethrowAsVolartError();
            impl_->ReleaseScratch();
        }
    }
}

Buffer Context::Upload(const void* data, std::size_t bytes) {
    Buffer b = MakeBuffer(bytes, data);
    impl_->stats.bytes_up += bytes;
    impl_->stats.uploads += 1;
    return b;
}

void Context::Write(Buffer& buffer, const void* data, std::size_t bytes, std::size_t offset) {
    if (offset + bytes > buffer.bytes()) {
        throw InvalidArgument("Context::Write: " + std::to_string(bytes) + " bytes at offset " +
                              std::to_string(offset) + " overrun a buffer of " +
                              std::to_string(buffer.bytes()));
    }
    try {
        impl_->queue.enqueueWriteBuffer(buffer.impl()->buffer, CL_TRUE, offset, bytes, data);
    } catch (const cl::Error&) {
        detail::RethrowAsVolartError();
    }
    impl_->stats.bytes_up += bytes;
    impl_->stats.uploads += 1;
}

void Context::Download(const Buffer& buffer, void* data, std::size_t bytes,
                       std::size_t offset) const {
    if (buffer.empty() || offset + bytes > buffer.bytes()) {
        throw InvalidArgument("Context::Download: " + std::to_string(bytes) + " bytes at offset " +
                              std::to_string(offset) + " overrun a buffer of " +
                              std::to_string(buffer.bytes()));
    }
    try {
        impl_->queue.enqueueReadBuffer(buffer.impl()->buffer, CL_TRUE, offset, bytes, data);
    } catch (const cl::Error&) {
        detail::RethrowAsVolartError();
    }
    impl_->stats.bytes_down += bytes;
    impl_->stats.downloads += 1;
}

Buffer Context::Clone(const Buffer& buffer) {
    Buffer b = Allocate(buffer.bytes());
    try {
        impl_->queue.enqueueCopyBuffer(buffer.impl()->buffer, b.impl()->buffer, 0, 0,
                                       buffer.bytes());
    } catch (const cl::Error&) {
        detail::RethrowAsVolartError();
    }
    return b;
}

void Context::FillFloat(Buffer& buffer, float value) {
    try {
        impl_->queue.enqueueFillBuffer(buffer.impl()->buffer, value, 0,
                                       buffer.bytes() / sizeof(float) * sizeof(float));
    } catch (const cl::Error&) {
        detail::RethrowAsVolartError();
    }
}

void Context::Finish() const {
    try {
        impl_->queue.finish();
    } catch (const cl::Error&) {
        detail::RethrowAsVolartError();
    }
}

const cl::Program& Context::Impl::Program(const std::string& name, const std::string& options,
                                          const std::string& generated) {
    const std::string key = name + '\n' + options + '\n' + generated;
    if (auto it = programs.find(key); it != programs.end()) return it->second;
    const std::string_view source = detail::EmbeddedKernelSource(name);
    if (source.empty()) throw Error("no embedded OpenCL kernel named '" + name + "'");
    // The compiler's warnings are for developers (VOLART_VERBOSE=1, volart --verbose); users saw
    // "434 warnings generated." on stderr (PoCL on AVX2 warns of every float16 argument). A failed
    // build still throws with its whole log.
    const char* verbose = std::getenv("VOLART_VERBOSE");
    const bool warnings = verbose != nullptr && *verbose != '\0' && std::string(verbose) != "0";
    const std::string all_options =
        std::string("-cl-std=CL1.2 ") + (warnings ? "" : "-w ") + options;
    cl::Program program;
    try {
        program = cl::Program(
            context, generated.empty()
                         ? std::string(source)
                         : std::string(source) + "\n#line 1 \"generated code\"\n" + generated);
    } catch (const cl::Error&) {
        detail::RethrowAsVolartError();
    }
    try {
        program.build({device}, all_options.c_str());
    } catch (const cl::Error& e) {
        std::string log;
        try {
            log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device);
        } catch (const cl::Error&) {
            log = "(no build log available)";
        }
        throw BuildError(name + ".cl", info.name, all_options, log);
    }
    return programs.emplace(key, std::move(program)).first->second;
}

namespace detail {

Kernel::Kernel(Context& context, const std::string& program, const std::string& entry,
               const std::string& options, const std::string& generated)
    : context_(context), name_(program + ".cl:" + entry) {
    auto& impl = context.impl();
    const std::string key = program + '\n' + options + '\n' + generated + '\n' + entry;
    auto it = impl.kernels.find(key);
    if (it == impl.kernels.end()) {
        const cl::Program& p = impl.Program(program, options, generated);
        try {
            it = impl.kernels.emplace(key, cl::Kernel(p, entry.c_str())).first;
        } catch (const cl::Error& e) {
            throw OpenCLError("clCreateKernel(" + name_ + ")", e.err());
        }
    }
    kernel_ = it->second;
}

void Kernel::SetArg(cl_uint index, const Buffer& buffer) {
    if (buffer.empty()) {
        throw InvalidArgument(name_ + ": argument " + std::to_string(index) +
                              " is an empty buffer");
    }
    try {
        kernel_.setArg(index, buffer.impl()->buffer);
    } catch (const cl::Error& e) {
        throw OpenCLError("clSetKernelArg(" + name_ + ", " + std::to_string(index) + ")", e.err());
    }
}

void Kernel::SetRaw(cl_uint index, std::size_t bytes, const void* value) {
    try {
        kernel_.setArg(index, bytes, value);
    } catch (const cl::Error& e) {
        throw OpenCLError("clSetKernelArg(" + name_ + ", " + std::to_string(index) + ")", e.err());
    }
}

void Kernel::Launch1D(std::size_t n, std::size_t local) { Launch(1, {n, 1, 1}, {local, 1, 1}); }

void Kernel::Launch2D(std::size_t width, std::size_t height, std::size_t local_x,
                      std::size_t local_y) {
    Launch(2, {width, height, 1}, {local_x, local_y, 1});
}

void Kernel::Launch3D(glm::ivec3 size, glm::ivec3 local) {
    Launch(3, {std::size_t(size.x), std::size_t(size.y), std::size_t(size.z)},
           {std::size_t(local.x), std::size_t(local.y), std::size_t(local.z)});
}

void Kernel::LaunchRows(glm::ivec3 size, int lanes, int rows) {
    size.y = (size.y + rows - 1) / rows;
    if (lanes == 1) return Launch3D(size, kRowGroup);
    Launch3D({(size.x + lanes - 1) / lanes, size.y, size.z}, {256 / lanes, 1, 1});
}

void Kernel::Launch(int dims, std::array<std::size_t, 3> global, std::array<std::size_t, 3> local) {
    auto& impl = context_.impl();
    // Shrink the work-group to what the device allows, keeping its shape.
    while (local[0] * local[1] * local[2] > impl.info.max_work_group_size) {
        auto& largest = *std::max_element(local.begin(), local.end());
        largest = std::max<std::size_t>(1, largest / 2);
    }
    for (int d = 0; d < 3; ++d) {
        if (global[d] == 0) return;  // nothing to do
        // Never launch a work-group wider than the problem: that only runs idle work-items.
        while (local[d] > 1 && local[d] / 2 >= global[d]) local[d] /= 2;
        global[d] = (global[d] + local[d] - 1) / local[d] * local[d];
    }
    try {
        cl::NDRange g = dims == 1   ? cl::NDRange(global[0])
                        : dims == 2 ? cl::NDRange(global[0], global[1])
                                    : cl::NDRange(global[0], global[1], global[2]);
        cl::NDRange l = dims == 1   ? cl::NDRange(local[0])
                        : dims == 2 ? cl::NDRange(local[0], local[1])
                                    : cl::NDRange(local[0], local[1], local[2]);
        impl.queue.enqueueNDRangeKernel(kernel_, cl::NullRange, g, l);
    } catch (const cl::Error& e) {
        throw OpenCLError("clEnqueueNDRangeKernel(" + name_ + ")", e.err());
    }
    impl.stats.kernel_launches += 1;
}

}  // namespace detail
}  // namespace volart
