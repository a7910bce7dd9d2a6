// Internal: the registry of image buffers, one entry each (include/volart/image.hpp describes
// them). It gives the names, the EXR channels and what the ray caster's write stage stores in each
// channel (OpenCL C over `const RayResult* r`, kernels/render/result.clh), so adding a buffer is
// one entry here.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "volart/image.hpp"

namespace volart::detail {

struct BufferInfo {
    BufferKind kind;
    const char* name;
    std::vector<std::string> exr_channels;
    std::vector<std::string> device_values;  // one per channel (the march's only)
    BufferSource source = BufferSource::kMarch;
    const char* written_by = "the ray caster";
};

std::span<const BufferInfo> BufferRegistry();
const BufferInfo& BufferInfoOf(BufferKind kind);

}  // namespace volart::detail
