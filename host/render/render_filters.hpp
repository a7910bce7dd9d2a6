// Internal: turning a render's filters (include/volart/render_filters.hpp) into the definitions of
// the ray caster's hooks (kernels/render/sample.clh), their parameter block and the control
// volumes they read.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "host/core/cl.hpp"
#include "volart/render.hpp"

namespace volart::detail {

// What the filters need to know of the render to pack their parameters.
struct FilterContext {
    Context* context = nullptr;
    float near = 0.0f, far = 1.0f;  // the marched box's depth range along the rays
    glm::vec3 background{0.0f};
    float step = 1.0f;         // the march's world step
    float voxel = 1.0f;        // the grid's smallest world spacing
    float value_range = 1.0f;  // the transfer function's value range (1 without one)
    int lanes = 1;             // the program's lanes: 1, or the packets' (4, 8 or 16)
    RenderMode mode = RenderMode::kDvr;
    const Volume* volume = nullptr;  // the rendered volume (none for deferred CVG)
};

// Where a filter makes opacity whatever the transfer function says, which the march must visit:
// where `channel` of the rendered volume is at most `below` (world units: a hypertexture's reach
// around its surface), and what that region reaches when swept along `sweep` (world; drips hang
// below the surface). Beyond the grid, the channel continues as a distance: the region reaches
// `below` beyond the grid's box, and the sweep further.
struct MarchedNear {
    std::string channel;
    float below = 0.0f;
    glm::vec3 sweep{0.0f};
};

// The generated code, the filter block and the control-volume slots of a render.
struct FilterProgram {
    static constexpr int kControlSlots = 4;
    std::string code;       // the hooks and rc0 .. rc3, appended to the ray caster's program
    std::string functions;  // device functions the hooks call (render expressions)
    std::vector<cl_float4> block;
    std::vector<const ControlVolume*> controls;  // slot i is rc<i>
    bool geometry = false, cutaway = false, sample = false, normal = false;
    bool gradient = false;    // a sample filter reads the gradient
    bool no_skip = false;     // empty-space skipping does not hold (samples move, or a 2D
                              // transfer function makes opacity where the 1-D one has none)
    bool classifies = false;  // a TransferFunction2D gives colour and opacity
    bool lane_form = true;    // every filter has a lane form (the packets can run them)
    bool makes_opacity = false;  // a sample filter may give transparent samples opacity, within
                                 // the regions of `near`
    std::vector<MarchedNear> near;
    std::vector<std::shared_ptr<const ControlVolume>> owned;  // slots the filters made themselves
};

// Checks every filter (InvalidArgument "render settings: filters[i] (name): ..."), packs its
// parameters and generates the hooks. Throws for more than kControlSlots control volumes.
FilterProgram CompileFilters(const std::vector<RenderFilter>& filters, const FilterContext& ctx);

// Appends the arguments of the four control slots (unused ones bound to `stand_in`).
void BindFilterControls(Kernel& kernel, const FilterProgram& program, const Buffer& stand_in);

}  // namespace volart::detail
