// Volumes from stacks of 2-D images, as microscopes and CT consoles export them: a folder of
// slice files, or one multi-page TIFF, read through OpenImageIO (volart's image module).
#pragma once

#include <filesystem>
#include <glm/glm.hpp>
#include <vector>

#include "volart/host_volume.hpp"

namespace volart {

struct SliceStackOptions {
    glm::vec3 spacing{1.0f};  // between pixel centres along x and y, between slices along z
    glm::vec3 origin{0.0f};   // the centre of the first slice's first pixel
    int channel = 0;          // the channel read from each image (0: grey, or red)
};

// A folder's slice files: those whose names end in .tif, .tiff or .png (any case) and do not
// start with ".", in natural order (numbers in names compare by value: slice2 before slice10,
// img_009 before img_010). IoError if the folder cannot be listed.
std::vector<std::filesystem::path> SliceFiles(const std::filesystem::path& folder);

// Reads a stack: `path` is a folder (its SliceFiles in order, each one slice or, multi-page,
// several), or one image file whose pages are the slices. Slice k's pixel at column i and row j
// (rows top first, as image files store them) is voxel (i, j, k); the voxels keep the images'
// pixel type (half floats become float). Throws IoError for a file that cannot be read (naming
// it) and for a folder without slice files; InvalidArgument naming the file (and page) for a
// slice whose size or pixel type differs from the first one's, a channel an image lacks, 3-D
// images or pixel types no VoxelType holds, more voxels than the readers' 64 GiB, or spacing
// that is not positive and finite.
HostVolume ReadSliceStack(const std::filesystem::path& path, const SliceStackOptions& options = {});

}  // namespace volart
