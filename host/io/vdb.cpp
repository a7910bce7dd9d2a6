// OpenVDB files through the OpenVDB library: WriteVdb turns a volume object's channels into sparse
// grids with tools::copyFromDense (tolerance 0, so every stored value is exact), ReadVdb densifies
// one float grid with tools::copyToDense after checking its box against the size limit, and
// ReadVdbGrids lists the grids from their metadata. The only file that includes OpenVDB's headers
// (they are heavy); OpenVDB's exceptions become IoError or Unsupported naming the file here.
#include "volart/vdb.hpp"

#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <new>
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
// openvdb::FloatTree::treeType(): the grids volart reads, the only trees LayoutCheck walks.
constexpr const char* kFloatTree = "Tree_float_5_4_3";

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

// OpenVDB 10 takes the lengths, counts and offsets in a file as they are (fuzz_vdb found each):
// a corrupt name length made io::File::open allocate 1.5 GB, a count read past the end of the file
// loops on uninitialised values, and a compressed chunk's stored size is copied into a node's
// buffer whatever the buffer's size (bloscFromStream: a heap overflow). This walks what File::open,
// readAllGridMetadata and readGrid read, in their order, and refuses a file where a length, count
// or offset does not fit, before OpenVDB reads it. Trees are walked for float grids, the only ones
// volart reads (kFloatTree); other grids' trees are never read.
class LayoutCheck {
  public:
    explicit LayoutCheck(const fs::path& path) : path_(path), in_(path, std::ios::binary) {
        in_.seekg(0, std::ios::end);
        size_ = std::int64_t(in_.tellg());
        in_.seekg(0);
        if (!in_ || size_ < 0) ThrowIoError(path_, "cannot read it: " + io_detail::ErrnoText());
    }

    // After CheckMagic, which accepted the magic number and the version.
    void Run() {
        Skip(8, "the magic number");
        version_ = Read<std::uint32_t>("the format version");
        Skip(8, "the library version");
        const bool offsets = Read<std::uint8_t>("the header's grid-offsets flag") != 0;
        Uuid();
        Meta("the file's metadata");
        if (!offsets) {
            throw Unsupported(path_.string() +
                              ": a streamed OpenVDB file (written without grid offsets, as "
                              "openvdb::io::Stream writes); volart reads files written by "
                              "openvdb::io::File");
        }
        const auto grids = Read<std::int32_t>("the grid count");
        for (std::int32_t g = 0; g < grids; ++g) {
            grid_.clear();
            grid_ = String("grid descriptor " + std::to_string(g) + "'s name");
            Grid();
        }
    }

  private:
    // The stream only moves forward (every offset is checked to lie ahead), by reads and
    // ignore(): seekg and tellg would each cost a system call, millions of them for a large tree.
    std::int64_t Left() const { return size_ - pos_; }
    void MoveTo(std::int64_t at) {
        in_.ignore(std::streamsize(at - pos_));
        pos_ = at;
    }
    [[noreturn]] void Corrupt(const std::string& what) {
        ThrowIoError(path_, "a corrupt OpenVDB file: " +
                                (grid_.empty() ? "" : "in grid '" + Printable(grid_) + "', ") +
                                what);
    }
    void Need(std::uint64_t bytes, const std::string& what) {
        if (bytes > std::uint64_t(Left())) {
            Corrupt(what + " takes " + Number(double(bytes)) + " bytes, more than the " +
                    Number(double(Left())) + " left of the file's " + Number(double(size_)));
        }
    }
    void Skip(std::uint64_t bytes, const std::string& what) {
        Need(bytes, what);
        MoveTo(pos_ + std::int64_t(bytes));
    }
    template <class T>
    T Read(const std::string& what) {
        Need(sizeof(T), what);
        T value{};
        in_.read(reinterpret_cast<char*>(&value), sizeof value);
        pos_ += std::int64_t(sizeof value);
        return value;
    }
    std::string String(const std::string& what) {
        const auto length = Read<std::uint32_t>(what + "'s length");
        Need(length, what);
        std::string text(length, '\0');
        in_.read(text.data(), std::streamsize(length));
        pos_ += length;
        return text;
    }
    // OpenVDB reads the UUID with boost's operator>>, which skips white space between its
    // characters; every writer stores 36 characters without any.
    void Uuid() {
        char text[36];
        Need(sizeof text, "the header's UUID");
        in_.read(text, sizeof text);
        pos_ += std::int64_t(sizeof text);
        for (int i = 0; i < 36; ++i) {
            const bool hyphen = i == 8 || i == 13 || i == 18 || i == 23;
            if (hyphen ? text[i] != '-' : !std::isxdigit(static_cast<unsigned char>(text[i]))) {
                Corrupt("the header's UUID '" + Printable(std::string(text, sizeof text)) +
                        "' is not 32 hexadecimal digits in groups of 8-4-4-4-12");
            }
        }
    }
    // MetaMap::readMeta: a count, then each entry's name, type name, value size and value. A typed
    // value is read as its type's size whatever the file says, so the two must agree.
    void Meta(const std::string& what) {
        const auto count = Read<std::uint32_t>(what + "'s entry count");
        Need(std::uint64_t(count) * 12, what + "'s " + std::to_string(count) + " entries");
        for (std::uint32_t i = 0; i < count; ++i) {
            const std::string entry = what + " entry " + std::to_string(i);
            const std::string name = String(entry + "'s name");
            const std::string type = String(entry + "'s type name");
            const std::string item = what + " '" + Printable(name) + "'";
            const auto bytes = Read<std::uint32_t>(item + "'s size");
            if (type == openvdb::io::DelayedLoadMetadata::staticTypeName()) {
                DelayedLoad(bytes, item);
                continue;
            }
            if (type != openvdb::StringMetadata::staticTypeName() &&
                openvdb::Metadata::isRegisteredType(type)) {
                const auto fixed = openvdb::Metadata::createMetadata(type)->size();
                if (fixed != 0 && bytes != fixed) {
                    Corrupt(item + " of type " + Printable(type) + " says " +
                            std::to_string(bytes) + " bytes; the type holds " +
                            std::to_string(fixed));
                }
            }
            Skip(bytes, item);
        }
    }
    // io::DelayedLoadMetadata::readValue: a leaf count, then a mask and the leaves' compressed
    // sizes, each stored plain or compressed; the count sizes the vectors it allocates.
    void DelayedLoad(std::uint32_t bytes, const std::string& what) {
        Need(bytes, what);
        if (bytes == 0) return;
        const std::int64_t end = pos_ + bytes;
        const auto count = Read<std::uint32_t>(what + "'s leaf count");
        if (count > std::uint64_t(size_)) {
            Corrupt(what + " counts " + std::to_string(count) + " leaves in a file of " +
                    Number(double(size_)) + " bytes");
        }
        const auto mask = Read<std::uint32_t>(what + "'s mask size");
        Skip(mask > 0 ? mask : count, what + "'s mask");
        const auto sizes = Read<std::uint32_t>(what + "'s compressed-size size");
        if (sizes != std::numeric_limits<std::uint32_t>::max()) {
            Skip(sizes > 0 ? std::uint64_t(sizes) : std::uint64_t(count) * 8,
                 what + "'s compressed sizes");
        }
        if (pos_ > end) Corrupt(what + " holds more than its " + std::to_string(bytes) + " bytes");
        MoveTo(end);
    }
    // The rest of GridDescriptor::read (after the name), then at the grid's offset what
    // readAllGridMetadata and readGrid read: its metadata, transform and (float) tree. The next
    // descriptor starts at this grid's end.
    void Grid() {
        const std::string type = String("the grid type");
        const bool instance = !String("the instance parent").empty();
        const auto grid = Read<std::int64_t>("the grid offset");
        const auto block = Read<std::int64_t>("the data offset");
        const auto end = Read<std::int64_t>("the end offset");
        if (!(pos_ <= grid && grid <= block && block <= end && end <= size_)) {
            Corrupt("the offsets " + std::to_string(grid) + ", " + std::to_string(block) + " and " +
                    std::to_string(end) +
                    " are not in order after the descriptor within the file's " +
                    Number(double(size_)) + " bytes");
        }
        MoveTo(grid);
        const auto compression = Read<std::uint32_t>("the compression");
        Meta("the grid's metadata");
        Map("the transform");
        // An instance shares its parent's tree; OpenVDB reads none for it.
        const std::string half = std::string(kFloatTree) + "_HalfFloat";  // saved as half floats
        if (!instance && (type == kFloatTree || type == half)) {
            FloatTree(compression, type != kFloatTree);
        }
        if (pos_ > end) Corrupt("the grid runs past its end offset");
        MoveTo(end);
    }
    // math::Transform::read: the map's type name, then the map's fixed-size members (a frustum
    // holds a second map of its own).
    void Map(const std::string& what) {
        const std::string type = String(what + "'s map type");
        static const std::map<std::string, int> bytes = {{"AffineMap", 128},
                                                         {"UnitaryMap", 128},
                                                         {"ScaleMap", 120},
                                                         {"UniformScaleMap", 120},
                                                         {"TranslationMap", 24},
                                                         {"ScaleTranslateMap", 144},
                                                         {"UniformScaleTranslateMap", 144}};
        if (type == "NonlinearFrustumMap") {
            Skip(64, what + "'s frustum");  // the box, the taper and the depth, as doubles
            Map(what + "'s second map");
            return;
        }
        const auto found = bytes.find(type);
        if (found == bytes.end())
            Corrupt(what + " is of an unknown map type '" + Printable(type) + "'");
        Skip(std::uint64_t(found->second), what);
    }

    // A float tree: RootNode, InternalNode<5>, InternalNode<4> and LeafNode<float, 3>, each
    // ::readTopology, then every leaf's readBuffers.
    static constexpr std::uint64_t kInternal5 = 32768, kInternal4 = 4096, kLeaf = 512;
    using LeafMask = std::array<std::uint64_t, kLeaf / 64>;
    void FloatTree(std::uint32_t compression, bool half) {
        const std::string tree = "the tree";
        // OpenVDB reads one buffer a leaf, and only warns about another count.
        if (Read<std::int32_t>(tree + "'s buffer count") != 1)
            Corrupt(tree + " has a buffer count other than 1");
        Skip(4, tree + "'s background");
        const auto tiles = Read<std::uint32_t>(tree + "'s tile count");
        const auto children = Read<std::uint32_t>(tree + "'s child count");
        Need(std::uint64_t(tiles) * 17 + std::uint64_t(children) * 12,
             tree + "'s " + std::to_string(tiles) + " tiles and " + std::to_string(children) +
                 " children");
        for (std::uint32_t t = 0; t < tiles; ++t) {
            Skip(16, tree + "'s tiles");
            // OpenVDB reads the byte as a bool: any other value than 0 or 1 is undefined.
            if (Read<std::uint8_t>(tree + "'s tiles") > 1)
                Corrupt(tree + " has a tile whose active flag is not 0 or 1");
        }
        // The root's table, keyed by origin as OpenVDB's is (x, then y, then z): a later child at
        // an origin replaces an earlier one, and the buffers follow in the table's order.
        std::map<std::array<std::int32_t, 3>, std::vector<LeafMask>> table;
        for (std::uint32_t c = 0; c < children; ++c) {
            std::array<std::int32_t, 3> origin{};
            for (auto& o : origin) o = Read<std::int32_t>(tree + "'s child origins");
            std::vector<LeafMask> leaves;
            Internal(tree, kInternal5, compression, half, leaves);
            table[origin] = std::move(leaves);
        }
        for (const auto& [origin, leaves] : table) {
            for (const LeafMask& topology : leaves) {
                const LeafMask mask = Mask(tree + "'s leaf masks");
                // OpenVDB reads values for one of the two masks, by the stream's kind.
                if (mask != topology) Corrupt(tree + " has a leaf whose two value masks differ");
                Values(tree + "'s leaf values", kLeaf, Count(mask), compression, half);
            }
        }
    }
    LeafMask Mask(const std::string& what) {
        LeafMask mask{};
        Need(sizeof mask, what);
        in_.read(reinterpret_cast<char*>(mask.data()), sizeof mask);
        pos_ += std::int64_t(sizeof mask);
        return mask;
    }
    template <class Words>
    static std::uint64_t Count(const Words& mask) {
        std::uint64_t n = 0;
        for (std::uint64_t word : mask) n += std::uint64_t(__builtin_popcountll(word));
        return n;
    }
    // InternalNode::readTopology: the child and value masks, the values, then each child.
    void Internal(const std::string& tree, std::uint64_t size, std::uint32_t compression, bool half,
                  std::vector<LeafMask>& leaves) {
        std::vector<std::uint64_t> child(size / 64), value(size / 64);
        const std::string what = tree + "'s internal nodes";
        Need(size / 4, what);
        in_.read(reinterpret_cast<char*>(child.data()), std::streamsize(size / 8));
        in_.read(reinterpret_cast<char*>(value.data()), std::streamsize(size / 8));
        pos_ += std::int64_t(size / 4);
        Values(what, size, Count(value), compression, half);
        for (std::uint64_t i = 0; i < size; ++i) {
            if (!(child[i / 64] >> (i % 64) & 1)) continue;
            if (size == kInternal5) {
                Internal(tree, kInternal4, compression, half, leaves);
            } else {
                leaves.push_back(Mask(tree + "'s leaf topology"));
            }
        }
    }
    // io::readCompressedValues for `size` values of which `active` are on: an indicator byte,
    // up to two inactive values, a selection mask, then the values (all, or the active ones
    // where mask compression applies) as one chunk.
    void Values(const std::string& what, std::uint64_t size, std::uint64_t active,
                std::uint32_t compression, bool half) {
        const auto indicator = Read<std::int8_t>(what);
        // Compression.h's indicator values 2, 4 and 5 store inactive values, 3 to 5 a mask.
        if (indicator == 2 || indicator == 4 || indicator == 5) Skip(4, what);
        if (indicator == 5) Skip(4, what);
        if (indicator >= 3 && indicator <= 5) Skip(size / 8, what);
        const bool masked = (compression & openvdb::io::COMPRESS_ACTIVE_MASK) && indicator != 6;
        const std::uint64_t count = masked ? active : size;
        if (half && count == 0) return;  // HalfReader reads nothing for no values
        const std::uint64_t bytes = count * (half ? 2 : 4);
        if (!(compression & (openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ZIP))) {
            Skip(bytes, what);
            return;
        }
        // bloscFromStream and unzipFromStream: a signed size, negative for a plain chunk.
        const auto stored = Read<std::int64_t>(what + "'s chunk size");
        if (stored <= 0 && std::uint64_t(-stored) != bytes) {
            Corrupt(what + ": a plain chunk of " + std::to_string(-stored) + " bytes for " +
                    std::to_string(bytes) + " bytes of values");
        }
        Skip(std::uint64_t(stored < 0 ? -stored : stored), what);
    }

    fs::path path_;
    std::ifstream in_;
    std::int64_t size_ = 0, pos_ = 0;
    std::uint32_t version_ = 0;
    std::string grid_;  // the name of the grid being walked, for messages
};

// An OpenVDB file opened for reading (voxels read on demand, without memory mapping).
class VdbInput {
  public:
    explicit VdbInput(const fs::path& path) : path_(path), file_(path.string()) {
        InitializeOpenVdb();
        CheckMagic();
        LayoutCheck(path_).Run();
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
        // Versions before 222 (OpenVDB 1, before 2013) laid out the header and the nodes
        // differently; LayoutCheck walks today's layout. (OpenVDB 13 refuses versions before 221.)
        constexpr std::uint32_t oldest = openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION;
        if (in.gcount() != sizeof version || version < oldest ||
            version > openvdb::OPENVDB_FILE_VERSION) {
            ThrowIoError(path_, "file format version " + std::to_string(version) +
                                    " is not one volart reads (" + std::to_string(oldest) + " to " +
                                    std::to_string(openvdb::OPENVDB_FILE_VERSION) + ")");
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
    } else if (info.type != "float") {
        info.counted = false;  // only float trees are walked (LayoutCheck), so only they are read
        return;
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
    const std::size_t bytes = result.volume.geometry.VoxelCount() * sizeof(float);
    try {
        result.volume.data.resize(bytes);
    } catch (const std::bad_alloc&) {
        char gib[32];
        std::snprintf(gib, sizeof gib, "%.1f", double(bytes) / double(1 << 30));
        ThrowIoError(path, what + ": its active voxels' box, " + std::to_string(size.x) + " x " +
                               std::to_string(size.y) + " x " + std::to_string(size.z) +
                               " float voxels (" + gib +
                               " GiB dense), does not fit in this machine's memory");
    }
    openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(
        box, reinterpret_cast<float*>(result.volume.data.data()));
    openvdb::tools::copyToDense(*grid, dense);
    result.grid = name;
    result.index_min = Vec(box.min());
    return result;
}

}  // namespace volart
