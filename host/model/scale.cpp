// f_scale: a channel multiplied by a control volume (kernels/model/scale.cl).
#include "host/model/control_access.hpp"
#include "volart/filters.hpp"

namespace volart {

void Scale(Volume& volume, const std::string& channel, const ControlVolume& factor) {
    volume.channel(channel);  // throws, naming the channels there are
    detail::CheckControl(factor, 1, volume, "scale");
    const detail::TargetGrid grid = detail::MakeTargetGrid(volume);
    const detail::FilterShape shape = detail::FilterShapeOf(volume, grid, &factor);
    detail::Kernel kernel(volume.context(), "model/scale", "scale", detail::LanesOption(shape),
                          detail::ControlCode(factor, "factor", &volume, shape));
    kernel.Args(volume.channel(channel), grid);
    detail::BindControl(kernel, factor);
    kernel.LaunchRows(volume.geometry().size, shape.lanes, shape.rows);
}

}  // namespace volart
