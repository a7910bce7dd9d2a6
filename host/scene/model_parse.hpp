// Internal: the modelling filters of scene files (objects.NAME.filters, docs/scene-format.md),
// one table entry per kind in host/scene/model_parse.cpp: its name, keys, parser, the arity of
// the control volume it reads, and how it runs on the object being built.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "host/scene/json_node.hpp"
#include "volart/chain.hpp"
#include "volart/scene.hpp"

namespace volart::detail {

// What running a filter needs from the scene being built: its transfer functions, and its control
// volumes (a stored one that names the object being filtered reads it as it is now).
struct FilterRuntime {
    std::function<const DeviceTransferFunction&(const std::string&)> table;
    std::function<ControlVolume(const std::string&)> control;
    // The same as a chain step reads it: a stored one naming the object being filtered reads its
    // channels as the earlier steps leave them (ChainControl::Own).
    std::function<ChainControl(const std::string&)> chain_control;
};

FilterSpec ParseModelFilter(const Node& n);
// "clamp" or "zero", the boundary rule of a stored control volume or a distortion.
ControlVolume::Boundary ParseBoundary(const Node& b);
// 1 to 4 strings: a string alone or an array of them.
std::vector<Node> OneToFour(const Node& n, const char* what);
// The components the filter wants of its control volume (0: it reads none), and the key naming it.
int WantedArity(const FilterSpec& f);
const char* ControlKey(const FilterSpec& f);
// Whether one of the filter's channel fields (source, channel, output, channels, into) names
// `channel`.
bool NamesChannel(const FilterSpec& f, const std::string& channel);
// Runs an object's filters in order, each run of point-wise ones (scale, lookup, materialise) as
// one FilterChain, fused unless the context says otherwise; `cvg`, if given, is the first step,
// the object's voxels from its CVG term. The `temporary` channels go once the
// filters have run; one written and read only within one such run is never stored.
// `own_channels(name)` gives the object's channels that control volume `name` reads (none unless
// it is stored and names the object itself).
void ApplyModelFilters(
    Volume& volume, const std::vector<FilterSpec>& filters,
    const std::vector<std::string>& temporary,
    const std::function<std::vector<std::string>(const std::string&)>& own_channels,
    const FilterRuntime& runtime, const CvgTree* cvg = nullptr);

}  // namespace volart::detail
