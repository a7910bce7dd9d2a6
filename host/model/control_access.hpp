// Internal: how filters bind a control volume (include/volart/control.hpp) to their kernel, and
// the device layouts shared with kernels/common/{control,procedure}.clh.
#pragma once

#include <string>
#include <vector>

#include "host/core/cl.hpp"
#include "volart/control.hpp"

namespace volart::detail {

// Must match TargetGrid in kernels/common/control.clh: the grid a filter iterates over.
struct TargetGrid {
    cl_float4 i2w[3];  // voxel index -> world
    cl_int4 size;
};
// `index_to_point` defaults to the volume's index -> world.
TargetGrid MakeTargetGrid(const Volume& volume);
TargetGrid MakeTargetGrid(const Volume& volume, const glm::mat4& index_to_point);

// Must match ProcedureParams in kernels/common/procedure.clh.
struct ProcedureParams {
    cl_float4 center, axis, shape, half_size, noise, offset;
    cl_int blob_count, octaves, pad0, pad1;
    cl_float4 blobs[Procedure::kMaxBlobs];
};
// Checks `p` (InvalidArgument naming the procedure and the parameter) and packs it.
ProcedureParams PackProcedure(const Procedure& p);
// The device function of the kind, "procedure_<kind>".
std::string ProcedureFunction(Procedure::Kind kind);

// How a filter's program is built (kernels/common/lanes.clh): its lanes, and whether world y and
// z are the same along each row of the grid its work-items walk (the grid's rows run along world
// x), so that the parts of an expression that depend on nothing else are emitted once a row.
struct FilterShape {
    int lanes = 1;
    bool yz_in_rows = false;
    // Whether world x is the same in every row of a column of the grid, and the rows a work-item
    // walks (FOR_TARGET_ROWS), so that the parts of an expression in x alone are computed once
    // for them: kernel.LaunchRows(size, shape.lanes, shape.rows).
    bool x_in_columns = false;
    int rows = 1;
};
// Whether `volume`'s grid can be gathered from in lanes: the pair reads along x need two voxels,
// the indices are 32-bit.
bool GathersInLanes(const Volume& volume);
// The shape of a filter over `volume` walking `grid`, driven by `control` (null: none): the
// context's filter_lanes(), or 1 lane where a grid it gathers from has one voxel across x or 2^31
// voxels (the vector reads take pairs along x, with 32-bit indices), or an expression has no
// lane form (bias and gain, or fbm and turbulence with varying lacunarity or gain).
FilterShape FilterShapeOf(const Volume& volume, const TargetGrid& grid,
                          const ControlVolume* control);
// The build option for `shape`.
std::string LanesOption(const FilterShape& shape);
// OpenCL C defining the control function `name` declared by CONTROL_DECLARE(name), for a program
// of `shape`. `target` is the grid the consuming kernel's work-items walk at its world points
// (the voxel index being TargetVoxel::at), or null when the consumer reads at other points: a
// stored control volume on the same grid as `target` is then read voxel by voxel, without
// interpolation.
std::string ControlCode(const ControlVolume& control, const std::string& name, const Volume* target,
                        const FilterShape& shape);
// Whether the device function of `control` reads `buffer` (one of a stored control volume's
// channels), so that a kernel must not write it.
bool ReadsBuffer(const ControlVolume& control, const Buffer& buffer);
// Whether `control` can be read at arbitrary points in lanes (the ray caster's packets): stored
// grids the vector gathers reach and procedures, not expressions (whose lane code takes v and w
// from the row being filtered).
bool ReadsAnywhereInLanes(const ControlVolume& control);
// The volume a stored control volume reads (null for the other kinds), and its channels.
const Volume* StoredVolume(const ControlVolume& control);
const std::vector<std::string>& StoredChannels(const ControlVolume& control);
// Appends CONTROL_ARGS for `control`.
void BindControl(Kernel& kernel, const ControlVolume& control);
// For a filter whose control volume is optional: OpenCL C defining control `name` as 1 in its
// first component where no control volume is given, and its arguments (`stand_in`, any buffer of
// the context, is bound to every buffer argument and never read).
std::string UnitControlCode(const std::string& name);
void BindUnitControl(Kernel& kernel, const Buffer& stand_in);
// InvalidArgument unless `control` has `want` components and lives in `volume`'s context.
void CheckControl(const ControlVolume& control, int want, const Volume& volume,
                  const std::string& filter);

}  // namespace volart::detail
