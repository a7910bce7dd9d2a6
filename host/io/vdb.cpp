// OpenVDB files through the OpenVDB library: WriteVdb turns a volume object's channels into sparse
// grids with tools::copyFromDense (tolerance 0, so every stored value is exact), ReadVdb densifies
// one float grid with tools::copyToDense after checking its box against the size limit, and
// ReadVdbGrids lists the grids from their metadata. The only file that includes OpenVDB's headers
// (they are heavy); OpenVDB's exceptions become IoError or Unsupported naming the file here.
#include "volart/vdb.hpp"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "atomic_file.hpp"
#include "file_util.hpp"
#include "volart/error.hpp"

namespace volart {
namespace {

namespace fs = std::filesystem;
using io_detail::Printable;
constexpr auto Number = io_detail::NumberText;
using io_detail::ThrowIoError;

constexpr const char* kChannelMeta = "volart_channel";

void InitializeOpenVdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

// volart's index -> space map as OpenVDB's: OpenVDB multiplies row vectors (translation in the
// last row), glm column vectors (translation in the last column), so element [c][r] of the glm
// matrix is element [c][r] of OpenVDB's, each indexed the way its library indexes.
openvdb::math::Transform::Ptr TransformOf(const VolumeGeometry& geometry) {
    const glm::dmat4 m(geometry.IndexToSpace());
    openvdb::math::Mat4d a;
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) a[i][j] = m[i][j];
    }
    return openvdb::math::Transform::createLinearTransform(a);
}

openvdb::CoordBBox BoxOf(const glm::ivec3& size) {
    return openvdb::CoordBBox(openvdb::Coord(0, 0, 0),
                              openvdb::Coord(size.x - 1, size.y - 1, size.z - 1));
}

void CheckChannels(const std::vector<std::pair<std::string, HostVolume>>& channels) {
    if (channels.empty()) throw InvalidArgument("WriteVdb: no channels");
    const VolumeGeometry& g = channels.front().second.geometry;
    std::set<std::string> seen;
    for (const auto& [name, volume] : channels) {
        const std::string what = "WriteVdb: channel '" + Printable(name) + "'";
        if (name.empty()) throw InvalidArgument("WriteVdb: a channel has an empty name");
        if (!seen.insert(name).second) throw InvalidArgument(what + " is given twice");
        if (volume.type != VoxelType::kFloat) {
            throw InvalidArgument(what + " is " + VoxelTypeName(volume.type) +
                                  "; OpenVDB grids are written from float channels");
        }
        const VolumeGeometry& v = volume.geometry;
        if (v.size != g.size || v.spacing != g.spacing || v.origin != g.origin ||
            v.axes != g.axes) {
            throw InvalidArgument(what + " has a geometry other than channel '" +
                                  Printable(channels.front().first) + "''s");
        }
        if (glm::any(glm::lessThan(v.size, glm::ivec3(1))) ||
            volume.data.size() != v.VoxelCount() * sizeof(float)) {
            throw InvalidArgument(what + ": its data does not match its sizes");
        }
    }
    const glm::mat4 m = g.IndexToSpace();
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 3; ++r) {
            if (!std::isfinite(m[c][r])) throw InvalidArgument("WriteVdb: geometry not finite");
        }
    }
    if (std::abs(glm::determinant(glm::dmat3(m))) < 1e-300) {
        throw InvalidArgument("WriteVdb: the geometry's axes are singular");
    }
}

template <class Grid>
typename Grid::Ptr SparseGrid(const std::string& name, const std::string& channel,
                              const VolumeGeometry& geometry, typename Grid::ValueType* values) {
    using Value = typename Grid::ValueType;
    typename Grid::Ptr grid = Grid::create(openvdb::zeroVal<Value>());
    grid->setName(name);
    grid->setTransform(TransformOf(geometry));
    grid->insertMeta(kChannelMeta, openvdb::StringMetadata(channel));
    // Dense only reads `values` here (copyFromDense takes it as const).
    const openvdb::tools::Dense<Value, openvdb::tools::LayoutXYZ> dense(BoxOf(geometry.size),
                                                                        values);
    openvdb::tools::copyFromDense(dense, *grid, openvdb::zeroVal<Value>());
    return grid;
}

const float* FloatData(const HostVolume& volume) {
    return reinterpret_cast<const float*>(volume.data.data());
}

std::string ClassName(const openvdb::GridBase& grid) {
    return openvdb::GridBase::gridClassToString(grid.getGridClass());
}

// An OpenVDB file opened for reading (voxels read on demand, without memory mapping).
class VdbInput {
  public:
    explicit VdbInput(const fs::path& path) : path_(path), file_(path.string()) {
        InitializeOpenVdb();
        CheckMagic();
        try {
            file_.open(false);
        } catch (const openvdb::Exception& e) {
            ThrowIoError(path_, std::string("OpenVDB cannot read it: ") + e.what());
        }
    }
    ~VdbInput() {
        try {
            file_.close();
        } catch (...) {
        }
    }
    VdbInput(const VdbInput&) = delete;
    VdbInput& operator=(const VdbInput&) = delete;

    // The grids with their metadata and transforms, no voxels.
    openvdb::GridPtrVec Descriptions() {
        return Guarded([&] { return *file_.readAllGridMetadata(); });
    }
    openvdb::GridBase::Ptr Grid(const std::string& name) {
        return Guarded([&] { return file_.readGrid(name); });
    }
    std::vector<std::pair<std::string, std::string>> Metadata() {
        std::vector<std::pair<std::string, std::string>> out;
        const openvdb::MetaMap::Ptr meta = Guarded([&] { return file_.getMetadata(); });
        for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it) {
            out.emplace_back(it->first, it->second->str());
        }
        return out;
    }
    const fs::path& path() const { return path_; }

  private:
    // OpenVDB's File::open says "not a VDB file" without naming it; this names the file and the
    // bytes found, and refuses short files and unknown versions before OpenVDB reads them.
    void CheckMagic() const {
        std::ifstream in(path_, std::ios::binary);
        if (!in) ThrowIoError(path_, "cannot open: " + io_detail::ErrnoText());
        std::int64_t magic = 0;
        in.read(reinterpret_cast<char*>(&magic), sizeof magic);
        if (in.gcount() != sizeof magic || magic != openvdb::OPENVDB_MAGIC) {
            std::string start(reinterpret_cast<const char*>(&magic), std::size_t(in.gcount()));
            ThrowIoError(path_, "not an OpenVDB file: it starts with '" + Printable(start) +
                                    "', not OpenVDB's magic number 0x56444220 (\" BDV\")");
        }
        // OpenVDB itself only warns about a version from the future, then reads no grids.
        std::uint32_t version = 0;
        in.read(reinterpret_cast<char*>(&version), sizeof version);
        if (in.gcount() != sizeof version || version < openvdb::OPENVDB_FILE_VERSION_ROOTNODE_MAP ||
            version > openvdb::OPENVDB_FILE_VERSION) {
            ThrowIoError(path_, "file format version " + std::to_string(version) +
                                    " is not one this OpenVDB reads (" +
                                    std::to_string(openvdb::OPENVDB_FILE_VERSION_ROOTNODE_MAP) +
                                    " to " + std::to_string(openvdb::OPENVDB_FILE_VERSION) + ")");
        }
    }
    template <class F>
    auto Guarded(F&& f) -> decltype(f()) {
        try {
            return f();
        } catch (const openvdb::Exception& e) {
            ThrowIoError(path_, std::string("OpenVDB cannot read it: ") + e.what());
        }
    }

    fs::path path_;
    openvdb::io::File file_;
};

glm::ivec3 Vec(const openvdb::Coord& c) { return {c.x(), c.y(), c.z()}; }

VdbGridInfo InfoOf(const openvdb::GridBase& grid) {
    VdbGridInfo info;
    info.name = grid.getName();
    info.type = grid.valueType();
    info.grid_class = ClassName(grid);
    if (const auto meta = grid.getMetadata<openvdb::StringMetadata>(kChannelMeta)) {
        info.volart_channel = meta->value();
    }
    info.linear = grid.transform().isLinear();
    const openvdb::Vec3d voxel = grid.voxelSize();
    info.voxel_size = {voxel.x(), voxel.y(), voxel.z()};
    return info;
}

// Fills in the active voxel count and box, from the file's statistics if it has them (OpenVDB's
// writers add them), else from the voxels.
void AddCounts(VdbInput& input, const openvdb::GridBase& description, VdbGridInfo& info) {
    const auto count =
        description.getMetadata<openvdb::Int64Metadata>(openvdb::GridBase::META_FILE_VOXEL_COUNT);
    const auto lo =
        description.getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MIN);
    const auto hi =
        description.getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MAX);
    openvdb::CoordBBox box;
    if (count && lo && hi) {
        info.active_voxels = std::uint64_t(std::max<std::int64_t>(count->value(), 0));
        box = openvdb::CoordBBox(openvdb::Coord(lo->value()), openvdb::Coord(hi->value()));
    } else {
        const openvdb::GridBase::Ptr grid = input.Grid(info.name);
        info.active_voxels = grid->activeVoxelCount();
        box = grid->evalActiveVoxelBoundingBox();
    }
    if (info.active_voxels > 0) {
        info.bbox_min = Vec(box.min());
        info.bbox_max = Vec(box.max());
    }
}

std::string GridList(const std::vector<VdbGridInfo>& grids) {
    std::string list;
    for (const VdbGridInfo& g : grids) {
        list += (list.empty() ? "'" : ", '") + Printable(g.name) + "' (" + g.type + ")";
    }
    return list.empty() ? "no grids" : list;
}

// The geometry of the box from `lo` under the grid's affine map.
VolumeGeometry PlaceBox(const fs::path& path, const std::string& name,
                        const openvdb::math::Transform& transform, const openvdb::Coord& lo,
                        const glm::ivec3& size) {
    const std::string what = "grid '" + Printable(name) + "': transform: ";
    if (!transform.isLinear()) {
        throw Unsupported(path.string() + ": " + what + "a " + transform.mapType() +
                          " map is not linear; only affine transforms are read");
    }
    const openvdb::math::Mat4d a = transform.baseMap()->getAffineMap()->getMat4();
    const openvdb::Vec3d origin = transform.indexToWorld(lo);
    VolumeGeometry g;
    g.size = size;
    glm::dmat3 columns;
    for (int i = 0; i < 3; ++i) {
        const glm::dvec3 axis(a[i][0], a[i][1], a[i][2]);
        const double length = glm::length(axis);
        if (!(length > 0.0) || !std::isfinite(float(length))) {
            ThrowIoError(
                path, what + "index axis " + std::to_string(i) + " has length " + Number(length));
        }
        columns[i] = axis / length;
        g.spacing[i] = float(length);
        g.axes[i] = glm::vec3(columns[i]);
        g.origin[i] = float(origin[i]);
        if (!std::isfinite(g.origin[i])) ThrowIoError(path, what + "the origin is not finite");
    }
    if (std::abs(glm::determinant(columns)) < 1e-6) {
        ThrowIoError(path, what + "the axis directions are (nearly) linearly dependent");
    }
    return g;
}

}  // namespace

bool IsVdbPath(const fs::path& path) { return io_detail::HasSuffix(path, ".vdb"); }

std::vector<std::string> WriteVdb(
    const fs::path& path, const std::vector<std::pair<std::string, HostVolume>>& channels,
    const std::vector<std::pair<std::string, std::string>>& metadata) {
    CheckChannels(channels);
    InitializeOpenVdb();
    const VolumeGeometry& geometry = channels.front().second.geometry;
    const auto find = [&](const char* name) -> const HostVolume* {
        for (const auto& [n, v] : channels) {
            if (n == name) return &v;
        }
        return nullptr;
    };
    const HostVolume* rgb[3] = {find("red"), find("green"), find("blue")};
    const bool color = rgb[0] && rgb[1] && rgb[2];
    openvdb::GridPtrVec grids;
    std::set<std::string> names;
    const auto add = [&](openvdb::GridBase::Ptr grid, const std::string& channel) {
        if (!names.insert(grid->getName()).second) {
            throw InvalidArgument("WriteVdb: channel '" + Printable(channel) +
                                  "' would be a second grid named '" + grid->getName() + "'");
        }
        grids.push_back(grid);
    };
    for (const auto& [name, volume] : channels) {
        const bool is_rgb = name == "red" || name == "green" || name == "blue";
        if (is_rgb && color) continue;
        float* values = const_cast<float*>(FloatData(volume));
        const bool density = name == "opacity";
        openvdb::FloatGrid::Ptr grid =
            SparseGrid<openvdb::FloatGrid>(density ? "density" : name, name, geometry, values);
        grid->setGridClass(density ? openvdb::GRID_FOG_VOLUME : openvdb::GRID_UNKNOWN);
        add(grid, name);
    }
    if (color) {
        std::vector<openvdb::Vec3s> values(geometry.VoxelCount());
        for (std::size_t i = 0; i < values.size(); ++i) {
            values[i] = {FloatData(*rgb[0])[i], FloatData(*rgb[1])[i], FloatData(*rgb[2])[i]};
        }
        add(SparseGrid<openvdb::Vec3SGrid>("color", "red green blue", geometry, values.data()),
            "red");
    }
    openvdb::MetaMap file_meta;
    for (const auto& [key, value] : metadata) {
        file_meta.insertMeta(key, openvdb::StringMetadata(value));
    }
    WriteFileAtomically(path, [&](const fs::path& temp) {
        try {
            openvdb::io::File file(temp.string());
            file.write(grids, file_meta);
            file.close();
        } catch (const openvdb::Exception& e) {
            ThrowIoError(path, std::string("OpenVDB cannot write it: ") + e.what());
        }
    });
    std::vector<std::string> written;
    for (const auto& grid : grids) written.push_back(grid->getName());
    return written;
}

std::vector<VdbGridInfo> ReadVdbGrids(const fs::path& path) {
    VdbInput input(path);
    std::vector<VdbGridInfo> grids;
    for (const openvdb::GridBase::Ptr& d : input.Descriptions()) {
        grids.push_back(InfoOf(*d));
        AddCounts(input, *d, grids.back());
    }
    return grids;
}

VdbFile ReadVdb(const fs::path& path, const std::string& grid_name) {
    VdbFile result;
    VdbInput input(path);
    result.metadata = input.Metadata();
    const openvdb::GridPtrVec descriptions = input.Descriptions();
    for (const openvdb::GridBase::Ptr& d : descriptions) result.grids.push_back(InfoOf(*d));
    std::string name = grid_name;
    if (name.empty()) {
        const auto is_float = [](const VdbGridInfo& g) { return g.type == "float"; };
        auto first = std::find_if(result.grids.begin(), result.grids.end(),
                                  [&](auto& g) { return is_float(g) && g.name == "density"; });
        if (first == result.grids.end()) {
            first = std::find_if(result.grids.begin(), result.grids.end(), is_float);
        }
        if (first == result.grids.end()) {
            ThrowIoError(path, "no float grid to read; the file has " + GridList(result.grids));
        }
        name = first->name;
    }
    const auto named = std::find_if(result.grids.begin(), result.grids.end(),
                                    [&](const VdbGridInfo& g) { return g.name == name; });
    if (named == result.grids.end()) {
        ThrowIoError(path, "no grid named '" + Printable(name) + "'; the file has " +
                               GridList(result.grids));
    }
    if (named->type != "float") {
        throw Unsupported(path.string() + ": grid '" + Printable(name) + "' holds " + named->type +
                          " values; only float grids are read");
    }
    for (std::size_t i = 0; i < descriptions.size(); ++i) {
        AddCounts(input, *descriptions[i], result.grids[i]);
    }
    const openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(input.Grid(name));
    if (!grid) ThrowIoError(path, "grid '" + Printable(name) + "' is not a float grid");
    const std::string what = "grid '" + Printable(name) + "'";
    const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
    if (grid->activeVoxelCount() == 0 || box.empty()) {
        ThrowIoError(path, what + " is empty: it has no active voxels");
    }
    std::uint64_t sizes[3];
    glm::ivec3 size;
    for (int i = 0; i < 3; ++i) {
        sizes[i] = std::uint64_t(std::int64_t(box.max()[i]) - box.min()[i] + 1);
        if (sizes[i] > std::uint64_t(INT_MAX)) {
            ThrowIoError(path, what + ": the active voxels span " + std::to_string(sizes[i]) +
                                   " voxels on axis " + std::to_string(i));
        }
        size[i] = int(sizes[i]);
    }
    if (!io_detail::VolumeBytes(sizes, sizeof(float))) {
        ThrowIoError(path, what + ": its active voxels' box, " + std::to_string(size.x) + " x " +
                               std::to_string(size.y) + " x " + std::to_string(size.z) +
                               " float voxels, exceeds the " + io_detail::MaxVolumeText() +
                               " a volume may have");
    }
    result.volume.geometry = PlaceBox(path, name, grid->transform(), box.min(), size);
    result.volume.type = VoxelType::kFloat;
    result.volume.data.resize(result.volume.geometry.VoxelCount() * sizeof(float));
    openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(
        box, reinterpret_cast<float*>(result.volume.data.data()));
    openvdb::tools::copyToDense(*grid, dense);
    result.grid = name;
    result.index_min = Vec(box.min());
    return result;
}

}  // namespace volart
