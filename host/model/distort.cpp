// f_distort: a channel resampled at points moved by a control volume (kernels/model/distort.cl),
// into a new buffer that then replaces the output channel.
#include "host/model/control_access.hpp"
#include "volart/filters.hpp"

namespace volart {

void Distort(Volume& volume, const std::string& channel, const ControlVolume& offset,
             ControlVolume::Boundary boundary, const std::string& output) {
    const Buffer& source = volume.channel(channel);  // throws, naming the channels there are
    detail::CheckControl(offset, 3, volume, "distort");
    const std::string& target = output.empty() ? channel : output;
    // Into the existing output channel when the kernel does not read it: a new buffer costs a
    // page fault per 4 KiB on first write (30% of the pass's CPU time at 256^3 on PoCL).
    const bool direct = target != channel && volume.HasChannel(target) &&
                        !detail::ReadsBuffer(offset, volume.channel(target));
    Buffer result;
    if (!direct) result = volume.context().Allocate(volume.voxel_count() * sizeof(float));
    const Buffer& out = direct ? volume.channel(target) : result;
    const auto w2i = detail::AffineRows(volume.WorldToIndex());
    const detail::TargetGrid grid = detail::MakeTargetGrid(volume);
    const detail::FilterShape shape = detail::FilterShapeOf(volume, grid, &offset);
    detail::Kernel kernel(
        volume.context(), "model/distort", "distort",
        std::string(boundary == ControlVolume::Boundary::kZero ? "-DZERO_OUTSIDE=1"
                                                               : "-DZERO_OUTSIDE=0") +
            detail::LanesOption(shape),
        detail::ControlCode(offset, "offset", &volume, shape));
    kernel.Args(source, out, grid, w2i);  // AffineMap
    detail::BindControl(kernel, offset);
    kernel.LaunchRows(volume.geometry().size, shape.lanes, shape.rows);
    if (direct) return;
    if (!volume.HasChannel(target)) volume.AddChannel(target);
    volume.channel(target) = std::move(result);
}

}  // namespace volart
