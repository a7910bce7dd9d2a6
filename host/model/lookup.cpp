// f_lookup: channels from a transfer-function lookup of a control volume (kernels/model/lookup.cl);
// Classify is the lookup of the object's own channel into all four classified channels.
#include <set>

#include "host/model/control_access.hpp"
#include "volart/error.hpp"
#include "volart/filters.hpp"

namespace volart {
namespace {

void LookupImpl(Volume& volume, const ControlVolume& source, const DeviceTransferFunction& lut,
                const std::vector<LookupTarget>& targets, bool keep_nan) {
    detail::CheckControl(source, 1, volume, "lookup");
    if (targets.empty() || targets.size() > 4) {
        throw InvalidArgument("lookup: " + std::to_string(targets.size()) +
                              " target channels, want 1 to 4");
    }
    std::set<std::string> seen;
    cl_int4 component{};
    for (std::size_t k = 0; k < targets.size(); ++k) {
        if (!seen.insert(targets[k].channel).second)
            throw InvalidArgument("lookup: channel '" + targets[k].channel + "' is named twice");
        component.s[k] = cl_int(targets[k].component);
    }
    for (const auto& t : targets)
        if (!volume.HasChannel(t.channel)) volume.AddChannel(t.channel);
    Buffer* out[4];
    for (std::size_t k = 0; k < 4; ++k)
        out[k] = &volume.channel(targets[k < targets.size() ? k : 0].channel);
    const detail::TargetGrid grid = detail::MakeTargetGrid(volume);
    const detail::FilterShape shape = detail::FilterShapeOf(volume, grid, &source);
    const std::string options = "-DOUTPUTS=" + std::to_string(targets.size()) +
                                (keep_nan ? " -DCONTROL_KEEP_NAN" : "") +
                                detail::LanesOption(shape);
    detail::Kernel kernel(volume.context(), "model/lookup", "lookup", options,
                          detail::ControlCode(source, "source", &volume, shape));
    kernel.Args(*out[0], *out[1], *out[2], *out[3], component, grid, lut.table(), lut.entry_pairs(),
                cl_int(DeviceTransferFunction::kTableSize), lut.lo(), lut.inv_range());
    detail::BindControl(kernel, source);
    kernel.LaunchRows(volume.geometry().size, shape.lanes, shape.rows);
}

}  // namespace

void Lookup(Volume& volume, const ControlVolume& source, const DeviceTransferFunction& lut,
            const std::vector<LookupTarget>& targets) {
    LookupImpl(volume, source, lut, targets, false);
}

void Classify(Volume& volume, const DeviceTransferFunction& tf, const std::string& source) {
    using C = LookupComponent;
    LookupImpl(
        volume, ControlVolume::Stored(volume, {source}), tf,
        {{"opacity", C::kOpacity}, {"red", C::kRed}, {"green", C::kGreen}, {"blue", C::kBlue}},
        true);
}

}  // namespace volart
