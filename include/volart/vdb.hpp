// OpenVDB files (.vdb, through the OpenVDB library, which only host/io/vdb.cpp includes): a writer
// of volume objects (each channel a grid, as Blender and Houdini read them), a reader of one float
// grid as a dense HostVolume, and the list of a file's grids for `volart info`.
//
// Placement: OpenVDB puts voxel centres at integer index coordinates, as volart does (volume.hpp:
// voxel (i, j, k) has its centre at origin + axes * (spacing * (i, j, k))), so a grid's
// index -> world transform is the volume's VolumeGeometry::IndexToSpace() as it is, and volart's
// voxel (0, 0, 0) is the grid's index (0, 0, 0) when written. Spacing need not be uniform, nor the
// axes orthogonal: the transform is then a general affine map (some OpenVDB tools want uniform
// voxels, but the file is valid and Blender places it).
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/glm.hpp>
#include <string>
#include <utility>
#include <vector>

#include "volart/host_volume.hpp"

namespace volart {

// True for names ending in ".vdb" (any case): what ReadVolumeFile reads as OpenVDB (ReadVdb's
// default grid).
bool IsVdbPath(const std::filesystem::path& path);

// Writes a volume object, `channels` (name, volume) of float type on one grid, as an OpenVDB file
// with one grid per channel, all with the channels' index -> space transform (the geometry's
// IndexToSpace(), an affine map) and background 0:
//   "opacity"                 -> float grid "density", class fog volume;
//   "red", "green", "blue"    -> one vec3s grid "color" (only when all three are there; else each
//                                is a float grid of its own name);
//   any other channel ("geo") -> a float grid of its own name, class unknown.
// Each grid has the string metadata "volart_channel" (the channel name, or "red green blue" for
// "color"), so a reader can tell where it came from. The grids are sparse: voxels exactly equal
// to the background 0 (-0 included) are not stored; every other value, NaN included, is stored
// exactly. `metadata` becomes string metadata of the file (for example "creator" and
// "volart_command"). Written to a temporary name and renamed, as WriteNrrd does. Throws
// InvalidArgument for no channels, an empty or repeated name, a channel that is not float or whose
// geometry differs from the first's, a grid name used twice (a channel named "density" besides
// "opacity", say), a geometry that is not finite or whose axes are singular; IoError if writing
// fails. Returns the names of the grids written, in file order (the channels' order, "color" last).
std::vector<std::string> WriteVdb(
    const std::filesystem::path& path,
    const std::vector<std::pair<std::string, HostVolume>>& channels,
    const std::vector<std::pair<std::string, std::string>>& metadata = {});

// One grid of a file, as `volart info` prints it.
struct VdbGridInfo {
    std::string name;
    std::string type;        // OpenVDB's value type name: "float", "vec3s", "double", "bool", ...
    std::string grid_class;  // "fog volume", "level set", "staggered", "unknown"
    std::string volart_channel;  // its "volart_channel" metadata; empty if none
    std::uint64_t active_voxels = 0;
    glm::ivec3 bbox_min{0};      // index bounding box of the active voxels (inclusive);
    glm::ivec3 bbox_max{0};      // both 0 for an empty grid
    // False where the file stores no voxel count and box for the grid (OpenVDB's file_voxel_count
    // and file_bbox metadata) and it is not a float grid: volart reads only float grids' trees.
    bool counted = true;
    glm::dvec3 voxel_size{1.0};  // lengths of the index axes in world units
    bool linear = true;          // an affine index -> world map (not a frustum)
};

struct VdbFile {
    HostVolume volume;               // the grid read, float32, dense over its active bounding box
    std::string grid;                // its name
    glm::ivec3 index_min{0};         // the grid index of the volume's voxel (0, 0, 0)
    std::vector<VdbGridInfo> grids;  // every grid, in OpenVDB's order (by name)
    std::vector<std::pair<std::string, std::string>> metadata;  // the file's, as text
};

// Reads one float grid of an OpenVDB file: the one named `grid`; when `grid` is empty, the float
// grid "density" (the name Blender and Houdini give a fog volume, and WriteVdb gives opacity) if
// there is one, else the first float grid in OpenVDB's order (which is by name, not the order the
// grids were written in). It becomes a dense float volume over its active voxels' index bounding
// box (the grid's value at every voxel there, the background where nothing is stored), placed by
// the grid's affine transform: origin = the world position of the box's first voxel, spacing = the
// lengths of the index axes, axes = their directions.
// Throws IoError naming the file for a file that is not OpenVDB (its magic number), of a format
// version before 222 (OpenVDB 2.0, 2013) or newer than this OpenVDB's, corrupt (a length, count or
// offset of its header, metadata, descriptors, transforms or float trees that does not fit in the
// file, refused before OpenVDB reads it: docs/reliability.md), or that OpenVDB cannot read
// otherwise; Unsupported for a streamed file (written without grid offsets); IoError for no
// float grid (naming the grids there are and their types), no grid named `grid` (naming those
// there are), an empty grid (no active voxels), a box over the 64 GiB a volume may have (checked
// before allocating) or a singular or non-finite transform; Unsupported for a named grid that is
// not float (naming its type) and for a transform that is not linear (a frustum).
VdbFile ReadVdb(const std::filesystem::path& path, const std::string& grid = {});

// The grids of an OpenVDB file (in OpenVDB's order, by name), without reading their voxels where
// the file records their active voxel count and bounding box (OpenVDB's writers do; else a float
// grid is read to find them, and another grid's counts are left out: VdbGridInfo::counted). Throws
// as ReadVdb does for a file that is not OpenVDB, of a version it does not read, corrupt or
// streamed.
std::vector<VdbGridInfo> ReadVdbGrids(const std::filesystem::path& path);

}  // namespace volart
