// Materialise: a control volume stored into channels by kernels/model/materialise.cl (with the
// control volume's function appended to the program); GenerateExpression is the same pass in the
// grid's own space.
#include "host/model/control_access.hpp"
#include "volart/control.hpp"
#include "volart/error.hpp"

namespace volart {
namespace {

void MaterialiseAt(Volume& volume, const ControlVolume& control,
                   const std::vector<std::string>& channels, const glm::mat4& index_to_point,
                   bool world, bool keep_nan) {
    if (int(channels.size()) != control.components()) {
        throw InvalidArgument("materialise: " + std::to_string(channels.size()) +
                              " channels for a control volume of " +
                              std::to_string(control.components()) + " components (" +
                              control.Describe() + ")");
    }
    detail::CheckControl(control, control.components(), volume, "materialise");
    for (const auto& c : channels)
        if (!volume.HasChannel(c)) volume.AddChannel(c);
    Buffer* out[4];
    for (int k = 0; k < 4; ++k)
        out[k] = &volume.channel(channels[k < int(channels.size()) ? k : 0]);
    const detail::TargetGrid grid = detail::MakeTargetGrid(volume, index_to_point);
    const detail::FilterShape shape = detail::FilterShapeOf(volume, grid, &control);
    const std::string options = "-DCOMPONENTS=" + std::to_string(channels.size()) +
                                (keep_nan ? " -DCONTROL_KEEP_NAN" : "") +
                                detail::LanesOption(shape);
    // Voxel-by-voxel reads of a stored control volume are right only at world points.
    detail::Kernel kernel(
        volume.context(), "model/materialise", "materialise", options,
        detail::ControlCode(control, "control", world ? &volume : nullptr, shape));
    kernel.Args(*out[0], *out[1], *out[2], *out[3], grid);
    detail::BindControl(kernel, control);
    kernel.LaunchRows(volume.geometry().size, shape.lanes, shape.rows);
}

}  // namespace

void Materialise(Volume& volume, const ControlVolume& control,
                 const std::vector<std::string>& channels) {
    MaterialiseAt(volume, control, channels, volume.IndexToWorld(), true, false);
}

void GenerateExpression(Volume& volume, const Expression& e, const std::vector<float>& params,
                        const std::string& channel) {
    const ControlVolume control = ControlVolume::Expressions(volume.context(), {e}, params);
    // The expression's own values, NaN included: this is the expression, not a control volume.
    MaterialiseAt(volume, control, {channel}, volume.geometry().IndexToSpace(), false, true);
}

}  // namespace volart
