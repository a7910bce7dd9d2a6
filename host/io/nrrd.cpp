// The NRRD reader and writer, of single volumes (3-D) and of multi-channel volume objects (4-D,
// channel axis first). The reader first takes the header apart into fields, then interprets and
// cross-checks all of them, so that every error names the file and the field; only once the header
// is consistent, the size it implies is within bounds and the data on disk can hold it does it
// allocate the voxels and read (raw, gzip or ascii) straight into them. Channels are read
// interleaved, as stored, and separated afterwards.
#include <bzlib.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "atomic_file.hpp"
#include "file_util.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"

namespace volart {
namespace {

namespace fs = std::filesystem;
using io_detail::ErrnoText;
using io_detail::IsNative;
using io_detail::MaxVolumeText;
using io_detail::Printable;
using io_detail::SwapBytes;
using io_detail::ThrowIoError;
using io_detail::VolumeBytes;

constexpr std::size_t kMaxMagicBytes = 64;
constexpr std::size_t kMaxLineBytes = std::size_t(1) << 20;
// An attached header longer than this has lost its terminating empty line.
constexpr std::uint64_t kMaxHeaderBytes = std::uint64_t(16) << 20;
constexpr std::size_t kChunkBytes = std::size_t(1) << 20;
constexpr std::size_t kMaxAsciiToken = 128;

constexpr std::string_view kWhitespace = " \t\r\n\v\f";

std::string Lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

std::string_view Trim(std::string_view s) {
    const std::size_t begin = s.find_first_not_of(kWhitespace);
    if (begin == std::string_view::npos) return {};
    return s.substr(begin, s.find_last_not_of(kWhitespace) - begin + 1);
}

std::vector<std::string_view> Words(std::string_view s) {
    std::vector<std::string_view> words;
    std::size_t pos = 0;
    while ((pos = s.find_first_not_of(kWhitespace, pos)) != std::string_view::npos) {
        const std::size_t end = std::min(s.find_first_of(kWhitespace, pos), s.size());
        words.push_back(s.substr(pos, end - pos));
        pos = end;
    }
    return words;
}

// Lowercase, whitespace runs collapsed to one space: "Unsigned  Short" -> "unsigned short".
std::string Canonical(std::string_view s) {
    std::string out;
    for (std::string_view word : Words(s)) {
        if (!out.empty()) out += ' ';
        out += Lower(word);
    }
    return out;
}

std::optional<double> ParseDouble(std::string_view s) {
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
    return value;
}

template <class T>
std::optional<T> ParseInteger(std::string_view s) {
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    T value = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
    return value;
}

// The key/value that names the channels of a 4-D file: one quoted name per channel.
constexpr std::string_view kChannelsKey = "volart channels";

// Why `name` cannot name a channel, or null if it can. Quotes and backslashes would need escapes
// in the quoted list of kChannelsKey, control characters would break the header line.
const char* ChannelNameProblem(std::string_view name) {
    if (name.empty()) return "it is empty";
    for (char c : name) {
        if (c == '"' || c == '\\') return "it contains a quote or a backslash";
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
            return "it contains a newline or another control character";
        }
    }
    return nullptr;
}

template <std::size_t kSize>
void CopyStridedAs(const std::byte* src, std::size_t src_stride, std::byte* dst,
                   std::size_t dst_stride, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i, src += src_stride, dst += dst_stride) {
        std::memcpy(dst, src, kSize);
    }
}

// Copies `count` elements of `size` bytes from every `src_stride` bytes of `src` to every
// `dst_stride` bytes of `dst`: how channels are interleaved into a file's order and back. A fixed
// size per type lets the compiler turn each copy into one load and store.
void CopyStrided(const std::byte* src, std::size_t src_stride, std::byte* dst,
                 std::size_t dst_stride, std::size_t count, std::size_t size) {
    if (src_stride == size && dst_stride == size) {
        std::memcpy(dst, src, count * size);
        return;
    }
    switch (size) {
        case 1:
            return CopyStridedAs<1>(src, src_stride, dst, dst_stride, count);
        case 2:
            return CopyStridedAs<2>(src, src_stride, dst, dst_stride, count);
        case 4:
            return CopyStridedAs<4>(src, src_stride, dst, dst_stride, count);
        default:  // 8, the only other size of a VoxelType
            return CopyStridedAs<8>(src, src_stride, dst, dst_stride, count);
    }
}

struct FieldName {
    std::string_view compact;  // lowercase, without spaces
    std::string_view name;     // as the NRRD specification spells it
};

// Every field of the NRRD format; alternative spellings map to one name.
constexpr FieldName kFieldNames[] = {
    {"dimension", "dimension"},
    {"type", "type"},
    {"blocksize", "block size"},
    {"encoding", "encoding"},
    {"endian", "endian"},
    {"content", "content"},
    {"min", "min"},
    {"max", "max"},
    {"oldmin", "old min"},
    {"oldmax", "old max"},
    {"datafile", "data file"},
    {"lineskip", "line skip"},
    {"byteskip", "byte skip"},
    {"number", "number"},
    {"sampleunits", "sample units"},
    {"sizes", "sizes"},
    {"spacings", "spacings"},
    {"thicknesses", "thicknesses"},
    {"axismins", "axis mins"},
    {"axismaxs", "axis maxs"},
    {"centers", "centers"},
    {"centerings", "centers"},
    {"labels", "labels"},
    {"units", "units"},
    {"kinds", "kinds"},
    {"space", "space"},
    {"spacedimension", "space dimension"},
    {"spaceunits", "space units"},
    {"spaceorigin", "space origin"},
    {"spacedirections", "space directions"},
    {"measurementframe", "measurement frame"},
};

struct TypeName {
    std::string_view name;
    VoxelType type;
};

constexpr TypeName kTypeNames[] = {
    {"signed char", VoxelType::kInt8},
    {"int8", VoxelType::kInt8},
    {"int8_t", VoxelType::kInt8},
    {"uchar", VoxelType::kUInt8},
    {"unsigned char", VoxelType::kUInt8},
    {"uint8", VoxelType::kUInt8},
    {"uint8_t", VoxelType::kUInt8},
    {"short", VoxelType::kInt16},
    {"short int", VoxelType::kInt16},
    {"signed short", VoxelType::kInt16},
    {"signed short int", VoxelType::kInt16},
    {"int16", VoxelType::kInt16},
    {"int16_t", VoxelType::kInt16},
    {"ushort", VoxelType::kUInt16},
    {"unsigned short", VoxelType::kUInt16},
    {"unsigned short int", VoxelType::kUInt16},
    {"uint16", VoxelType::kUInt16},
    {"uint16_t", VoxelType::kUInt16},
    {"int", VoxelType::kInt32},
    {"signed int", VoxelType::kInt32},
    {"int32", VoxelType::kInt32},
    {"int32_t", VoxelType::kInt32},
    {"uint", VoxelType::kUInt32},
    {"unsigned int", VoxelType::kUInt32},
    {"uint32", VoxelType::kUInt32},
    {"uint32_t", VoxelType::kUInt32},
    {"float", VoxelType::kFloat},
    {"double", VoxelType::kDouble},
};

// Valid NRRD types that volart has no VoxelType for.
constexpr std::string_view kUnsupportedTypeNames[] = {
    "longlong", "long long", "long long int", "signed long long",   "signed long long int",
    "int64",    "int64_t",   "ulonglong",     "unsigned long long", "unsigned long long int",
    "uint64",   "uint64_t",  "block",
};

struct SpaceName {
    std::string_view name;
    std::string_view abbreviation;
    int dimension;
};

constexpr SpaceName kSpaceNames[] = {
    {"right-anterior-superior", "ras", 3},
    {"left-anterior-superior", "las", 3},
    {"left-posterior-superior", "lps", 3},
    {"right-anterior-superior-time", "rast", 4},
    {"left-anterior-superior-time", "last", 4},
    {"left-posterior-superior-time", "lpst", 4},
    {"scanner-xyz", "scanner-xyz", 3},
    {"scanner-xyz-time", "scanner-xyz-time", 4},
    {"3d-right-handed", "3d-right-handed", 3},
    {"3d-left-handed", "3d-left-handed", 3},
    {"3d-right-handed-time", "3d-right-handed-time", 4},
    {"3d-left-handed-time", "3d-left-handed-time", 4},
};

// Axis kinds that keep the data a scalar grid; every other kind (vectors, colours, tensors, lists)
// makes an axis hold components, which volart does not support yet.
constexpr std::string_view kScalarKinds[] = {"domain", "space", "time", "stub",
                                             "scalar", "none",  "???"};
constexpr std::string_view kCenterNames[] = {"cell", "node", "none", "???"};

enum class Encoding { kRaw, kGzip, kBzip2, kAscii };

struct Field {
    std::string value;
    int line = 0;
};

enum class LineEnd { kNewline, kEndOfFile };

// The two codecs of compressed NRRD data behind one interface for DecompressStream: Step
// decompresses from `in` into `out`, advancing both, and says whether a stream ended (kEnd) or
// what is wrong with the data; Restart begins the next of concatenated streams, which start with
// kMagic.
enum class CodecStep { kMore, kEnd, kError };

class GzipCodec {
  public:
    static constexpr std::string_view kName = "gzip";
    static constexpr std::string_view kMagic = "\x1f\x8b";
    // Deflate cannot compress better than about 1032:1, so a shorter stream is certainly
    // truncated; checking this first keeps a tiny corrupt file from making us allocate what its
    // header claims.
    static constexpr std::uint64_t kMaxRatio = 1032;
    GzipCodec() : ok_(inflateInit2(&stream_, 15 + 32) == Z_OK) {}  // 32: gzip or zlib wrapper
    ~GzipCodec() { inflateEnd(&stream_); }
    GzipCodec(const GzipCodec&) = delete;
    GzipCodec& operator=(const GzipCodec&) = delete;
    bool ok() const { return ok_; }
    void Restart() { inflateReset(&stream_); }
    CodecStep Step(const std::byte*& in, std::size_t& in_bytes, std::byte*& out,
                   std::size_t& out_bytes, std::string& error) {
        stream_.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(in));
        stream_.avail_in = uInt(std::min<std::size_t>(in_bytes, UINT_MAX / 2));
        stream_.next_out = reinterpret_cast<Bytef*>(out);
        stream_.avail_out = uInt(std::min<std::size_t>(out_bytes, UINT_MAX / 2));
        const uInt in_before = stream_.avail_in, out_before = stream_.avail_out;
        const int status = inflate(&stream_, Z_NO_FLUSH);
        in += in_before - stream_.avail_in;
        in_bytes -= in_before - stream_.avail_in;
        out += out_before - stream_.avail_out;
        out_bytes -= out_before - stream_.avail_out;
        if (status == Z_STREAM_END) return CodecStep::kEnd;
        if (status == Z_OK || status == Z_BUF_ERROR) return CodecStep::kMore;
        error = stream_.msg ? stream_.msg : zError(status);
        return CodecStep::kError;
    }

  private:
    z_stream stream_{};
    bool ok_;
};

// libbz2 (Debian's libbz2-dev), as Teem reads 'encoding: bzip2'.
class Bzip2Codec {
  public:
    static constexpr std::string_view kName = "bzip2";
    static constexpr std::string_view kMagic = "BZh";
    // 200 MB of zeros compress 1.18 million to 1 (python3's bz2, level 9); no data does much
    // better (runs of 255 bytes become 5, then a block of 900 kB a few dozen bytes).
    static constexpr std::uint64_t kMaxRatio = 2000000;
    Bzip2Codec() : ok_(BZ2_bzDecompressInit(&stream_, 0, 0) == BZ_OK) {}
    ~Bzip2Codec() {
        if (ok_) BZ2_bzDecompressEnd(&stream_);
    }
    Bzip2Codec(const Bzip2Codec&) = delete;
    Bzip2Codec& operator=(const Bzip2Codec&) = delete;
    bool ok() const { return ok_; }
    void Restart() {
        BZ2_bzDecompressEnd(&stream_);
        stream_ = bz_stream{};
        ok_ = BZ2_bzDecompressInit(&stream_, 0, 0) == BZ_OK;
    }
    CodecStep Step(const std::byte*& in, std::size_t& in_bytes, std::byte*& out,
                   std::size_t& out_bytes, std::string& error) {
        if (!ok_) {
            error = "cannot initialise libbz2";
            return CodecStep::kError;
        }
        stream_.next_in = reinterpret_cast<char*>(const_cast<std::byte*>(in));
        stream_.avail_in = unsigned(std::min<std::size_t>(in_bytes, UINT_MAX / 2));
        stream_.next_out = reinterpret_cast<char*>(out);
        stream_.avail_out = unsigned(std::min<std::size_t>(out_bytes, UINT_MAX / 2));
        const unsigned in_before = stream_.avail_in, out_before = stream_.avail_out;
        const int status = BZ2_bzDecompress(&stream_);
        in += in_before - stream_.avail_in;
        in_bytes -= in_before - stream_.avail_in;
        out += out_before - stream_.avail_out;
        out_bytes -= out_before - stream_.avail_out;
        if (status == BZ_STREAM_END) return CodecStep::kEnd;
        if (status == BZ_OK) return CodecStep::kMore;
        error = status == BZ_DATA_ERROR_MAGIC ? "not bzip2 data (no 'BZh' signature)"
                : status == BZ_MEM_ERROR      ? "out of memory"
                                              : "the data fails its checks";
        return CodecStep::kError;
    }

  private:
    bz_stream stream_{};
    bool ok_;
};

// Decompresses a stream read from `in` with Codec, across concatenated streams (as gzip and
// bzip2 themselves do), and checks that it ends properly (so the checksums are verified).
// Errors name `file` and `where`.
template <class Codec>
class DecompressStream {
  public:
    DecompressStream(std::streambuf& in, fs::path file, std::string where)
        : source_(in), file_(std::move(file)), where_(std::move(where)), buffer_(kChunkBytes) {
        if (!codec_.ok()) Fail("cannot initialise the " + std::string(Codec::kName) + " decoder");
    }

    // Decompresses up to `want` bytes into `out`; fewer only when the data has ended.
    std::size_t Read(std::byte* out, std::size_t want) {
        std::byte* const start = out;
        while (want > 0 && !ended_) {
            if (pending_ == 0 && !input_done_) Refill();
            if (stream_ended_) {
                // Another stream continues the data; anything else after the last is ignored.
                if (pending_ < Codec::kMagic.size() && !input_done_) Refill();
                if (pending_ >= Codec::kMagic.size() &&
                    std::memcmp(next_, Codec::kMagic.data(), Codec::kMagic.size()) == 0) {
                    codec_.Restart();
                    stream_ended_ = false;
                    continue;
                }
                ended_ = true;
                break;
            }
            if (pending_ == 0 && input_done_) {
                Fail("the " + std::string(Codec::kName) +
                     " stream is truncated: the file ends before the stream does");
            }
            std::string error;
            const CodecStep step = codec_.Step(next_, pending_, out, want, error);
            if (step == CodecStep::kEnd) stream_ended_ = true;
            if (step == CodecStep::kError) {
                Fail("the " + std::string(Codec::kName) + " data is corrupt: " + error);
            }
        }
        return std::size_t(out - start);
    }

  private:
    [[noreturn]] void Fail(const std::string& what) const {
        ThrowIoError(file_, where_ + ": " + what);
    }

    void Refill() {
        if (pending_ > 0) std::memmove(buffer_.data(), next_, pending_);
        const std::streamsize got =
            source_.sgetn(reinterpret_cast<char*>(buffer_.data()) + pending_,
                          std::streamsize(buffer_.size() - pending_));
        if (got <= 0) input_done_ = true;
        next_ = buffer_.data();
        pending_ += std::size_t(std::max<std::streamsize>(got, 0));
    }

    std::streambuf& source_;
    fs::path file_;
    std::string where_;
    std::vector<std::byte> buffer_;
    Codec codec_;
    const std::byte* next_ = nullptr;  // the input not yet decompressed
    std::size_t pending_ = 0;
    bool input_done_ = false;
    bool stream_ended_ = false;
    bool ended_ = false;
};

class NrrdReader {
  public:
    // kVolume reads 1- to 3-D files; kChannels also 4-D files with channels on the first axis.
    enum Dimensions { kVolume, kChannels };

    NrrdReader(const fs::path& path, Dimensions dimensions, const NrrdReadOptions& options)
        : path_(path), dimensions_(dimensions), options_(options) {}

    // The volume has the grid's geometry; for a 4-D file its data holds every channel,
    // interleaved as in the file.
    NrrdFile Read() {
        ReadHeader();
        Interpret();
        ReadData();
        return std::move(result_);
    }

    // After Read: the channel names, one ("geo") for a 1- to 3-D file.
    const std::vector<std::string>& channel_names() const { return channel_names_; }

  private:
    [[noreturn]] void Fail(std::string_view where, const std::string& what) const {
        ThrowIoError(path_, std::string(where) + ": " + what);
    }
    [[noreturn]] void FailField(std::string_view field, const std::string& what) const {
        Fail("field '" + std::string(field) + "'", what);
    }
    [[noreturn]] void FailUnsupported(std::string_view field, const std::string& what) const {
        throw Unsupported(path_.string() + ": field '" + std::string(field) + "': " + what);
    }

    const Field* Find(std::string_view name) const {
        const auto it = fields_.find(std::string(name));
        return it == fields_.end() ? nullptr : &it->second;
    }
    const std::string& Require(std::string_view name) const {
        const Field* field = Find(name);
        if (!field) FailField(name, "missing; every NRRD header needs it");
        return field->value;
    }

    // Reads up to '\n' into `line` (dropping "\n" or "\r\n"). Returns nullopt at the end of the
    // file when nothing was read.
    std::optional<LineEnd> ReadLine(std::string& line, std::size_t max_bytes, int line_number) {
        line.clear();
        for (;;) {
            const int c = file_.sbumpc();
            if (c == std::char_traits<char>::eof()) {
                if (line.empty()) return std::nullopt;
                break;
            }
            ++header_bytes_;
            if (c == '\n') {
                if (!line.empty() && line.back() == '\r') line.pop_back();
                return LineEnd::kNewline;
            }
            line += char(c);
            if (line.size() > max_bytes) {
                if (line_number == 1) {
                    Fail("magic",
                         "not a NRRD file: it does not start with a line such as NRRD0004");
                }
                Fail("line " + std::to_string(line_number),
                     "header line longer than " + std::to_string(max_bytes) + " bytes");
            }
        }
        if (line.back() == '\r') line.pop_back();
        if (line.empty()) return std::nullopt;
        return LineEnd::kEndOfFile;
    }

    void ReadHeader() {
        std::error_code error;
        const fs::file_status status = fs::status(path_, error);
        if (!fs::exists(status)) ThrowIoError(path_, "cannot open: no such file");
        if (fs::is_directory(status)) ThrowIoError(path_, "cannot open: it is a directory");
        errno = 0;
        if (!file_.open(path_, std::ios::in | std::ios::binary)) {
            ThrowIoError(path_, "cannot open: " + ErrnoText());
        }
        std::string line;
        if (!ReadLine(line, kMaxMagicBytes, 1)) ThrowIoError(path_, "the file is empty, not NRRD");
        ParseMagic(line);

        int line_number = 1;
        bool ended_by_empty_line = false;
        for (;;) {
            const std::optional<LineEnd> end = ReadLine(line, kMaxLineBytes, ++line_number);
            if (!end) break;
            if (*end == LineEnd::kNewline && line.empty()) {
                ended_by_empty_line = true;
                break;
            }
            ParseHeaderLine(line, line_number);
            if (*end == LineEnd::kEndOfFile) break;
            if (header_bytes_ > kMaxHeaderBytes) {
                Fail("header", "longer than " + std::to_string(kMaxHeaderBytes >> 20) +
                                   " MiB without the empty line that ends it");
            }
        }
        if (!ended_by_empty_line && !Find("data file")) {
            Fail("header",
                 "the file ends inside the header: an attached header must end with an empty "
                 "line before the data (or name its data with 'data file')");
        }
    }

    void ParseMagic(const std::string& line) {
        result_.header.magic = line;
        if (line.size() == 8 && line.compare(0, 7, "NRRD000") == 0 && line[7] >= '1' &&
            line[7] <= '5') {
            return;
        }
        if (line == "NRRD00.01") return;  // the magic of the earliest NRRD writers
        const bool newer =
            line.size() == 8 && line.compare(0, 4, "NRRD") == 0 &&
            std::all_of(line.begin() + 4, line.end(), [](char c) { return c >= '0' && c <= '9'; });
        if (newer) {
            throw Unsupported(path_.string() + ": magic '" + line +
                              "': a NRRD version this reader does not know (NRRD0001 to "
                              "NRRD0005)");
        }
        Fail("magic", "not a NRRD file: the first line is '" + Printable(line) +
                          "', expected NRRD0001 to NRRD0005");
    }

    void ParseHeaderLine(const std::string& line, int line_number) {
        if (line[0] == '#') {
            result_.header.comments.emplace_back(Trim(std::string_view(line).substr(1)));
            return;
        }
        const std::size_t key_end = line.find(":=");
        std::size_t colon = line.find(": ");
        if (colon == std::string::npos && line.back() == ':') colon = line.size() - 1;
        if (key_end != std::string::npos && (colon == std::string::npos || key_end < colon)) {
            if (key_end == 0) Fail("line " + std::to_string(line_number), "key/value with no key");
            result_.header.key_values.emplace_back(line.substr(0, key_end),
                                                   UnescapeValue(line.substr(key_end + 2)));
            return;
        }
        if (colon == std::string::npos) {
            Fail("line " + std::to_string(line_number),
                 "expected '<field>: <value>', '<key>:=<value>' or a '#' comment, got '" +
                     Printable(line) + "'");
        }
        std::string compact;
        for (char c : Lower(line.substr(0, colon))) {
            if (c != ' ' && c != '\t') compact += c;
        }
        const auto known = std::find_if(std::begin(kFieldNames), std::end(kFieldNames),
                                        [&](const FieldName& f) { return f.compact == compact; });
        if (known == std::end(kFieldNames)) {
            result_.header.ignored_fields.push_back(line);
            return;
        }
        const std::string name(known->name);
        if (const Field* previous = Find(name)) {
            FailField(name, "given twice, on lines " + std::to_string(previous->line) + " and " +
                                std::to_string(line_number));
        }
        fields_[name] =
            Field{std::string(Trim(std::string_view(line).substr(colon + 1))), line_number};
    }

    // NRRD key/value values escape a newline as "\n" and a backslash as "\\".
    static std::string UnescapeValue(std::string_view value) {
        std::string out;
        for (std::size_t i = 0; i < value.size(); ++i) {
            if (value[i] == '\\' && i + 1 < value.size() &&
                (value[i + 1] == 'n' || value[i + 1] == '\\')) {
                out += value[++i] == 'n' ? '\n' : '\\';
            } else {
                out += value[i];
            }
        }
        return out;
    }

    std::int64_t ParseIntField(std::string_view name, std::int64_t min_value) const {
        const std::string& text = Require(name);
        const std::optional<std::int64_t> value = ParseInteger<std::int64_t>(text);
        if (!value || *value < min_value) {
            FailField(name, "expected an integer of at least " + std::to_string(min_value) +
                                ", got '" + Printable(text) + "'");
        }
        return *value;
    }

    void Interpret() {
        InterpretType();
        InterpretSizes();
        InterpretEncoding();
        InterpretPerAxisFields();
        InterpretAxisKinds();
        InterpretChannelNames();
        InterpretGeometry();
        for (std::string_view name : {"min", "max", "old min", "old max"}) {
            if (const Field* field = Find(name); field && !ParseDouble(field->value)) {
                FailField(name, "expected a number, got '" + Printable(field->value) + "'");
            }
        }
        if (const Field* content = Find("content")) result_.header.content = content->value;
    }

    void InterpretType() {
        const std::string name = Canonical(Require("type"));
        const auto known = std::find_if(std::begin(kTypeNames), std::end(kTypeNames),
                                        [&](const TypeName& t) { return t.name == name; });
        if (known != std::end(kTypeNames)) {
            result_.volume.type = known->type;
            return;
        }
        if (std::find(std::begin(kUnsupportedTypeNames), std::end(kUnsupportedTypeNames), name) !=
            std::end(kUnsupportedTypeNames)) {
            FailUnsupported("type", "'" + Printable(Require("type")) +
                                        "' is not supported (8-, 16- and 32-bit integers, float "
                                        "and double are)");
        }
        FailField("type", "unknown type '" + Printable(Require("type")) + "'");
    }

    void InterpretSizes() {
        dimension_ = int(std::min<std::int64_t>(ParseIntField("dimension", 1), INT_MAX));
        result_.header.dimension = dimension_;
        if (dimension_ == 4 && dimensions_ == kVolume) {
            FailUnsupported("dimension",
                            "4-D data is not supported by ReadNrrd, which reads scalar volumes of "
                            "1 to 3 dimensions; read multi-channel files (channel axis first) "
                            "with ReadNrrdChannels");
        }
        if (dimension_ > 4) {
            FailUnsupported("dimension", std::to_string(dimension_) +
                                             "-D data is not supported: only volumes of 1 to 3 "
                                             "dimensions are, and 4-D files of channels");
        }
        const std::string& text = Require("sizes");
        const std::vector<std::string_view> words = Words(text);
        bool ok = int(words.size()) == dimension_;
        for (std::size_t i = 0; ok && i < words.size(); ++i) {
            const std::optional<std::int64_t> size = ParseInteger<std::int64_t>(words[i]);
            ok = size && *size > 0;
            if (ok) sizes_.push_back(std::uint64_t(*size));
        }
        if (!ok) {
            FailField("sizes", "expected " + std::to_string(dimension_) +
                                   " positive integers, got '" + Printable(text) + "'");
        }
        for (std::uint64_t size : sizes_) {
            if (size > std::uint64_t(INT_MAX)) {
                FailField("sizes", "'" + Printable(text) + "': an axis may have at most " +
                                       std::to_string(INT_MAX) + " samples");
            }
        }
        const std::optional<std::uint64_t> bytes =
            VolumeBytes(sizes_, VoxelTypeSize(result_.volume.type));
        if (!bytes) {
            FailField("sizes", "'" + Printable(text) + "' samples of type '" +
                                   VoxelTypeName(result_.volume.type) + "' exceed the " +
                                   MaxVolumeText() + " a volume may have");
        }
        data_bytes_ = *bytes;
    }

    // NrrdReadOptions::confine_data_files: the data file, symbolic links resolved, lies in the
    // header's folder or below it.
    void RequireInHeaderFolder(const std::string& written) const {
        std::error_code folder_error, data_error;
        const fs::path folder =
            fs::weakly_canonical(fs::absolute(path_, folder_error).parent_path(), folder_error);
        const fs::path data = fs::weakly_canonical(fs::absolute(data_path_), data_error);
        const fs::path inside = data.lexically_relative(folder);
        if (folder_error || data_error || inside.empty() || *inside.begin() == "..") {
            FailField("data file", "'" + Printable(written) + "' (" + data.string() +
                                       ") lies outside the header's folder " + folder.string() +
                                       ", where reading is confined (confine_data_files)");
        }
    }

    void InterpretEncoding() {
        const std::string& text = Require("encoding");
        result_.header.encoding = text;
        const std::string name = Lower(text);
        if (name == "raw") {
            encoding_ = Encoding::kRaw;
        } else if (name == "gzip" || name == "gz") {
            encoding_ = Encoding::kGzip;
        } else if (name == "bzip2" || name == "bz2") {
            encoding_ = Encoding::kBzip2;
        } else if (name == "ascii" || name == "text" || name == "txt") {
            encoding_ = Encoding::kAscii;
        } else if (name == "hex") {
            FailUnsupported("encoding",
                            "'" + text + "' is not supported (raw, gzip, bzip2 and ascii are)");
        } else {
            FailField("encoding", "unknown encoding '" + Printable(text) + "'");
        }

        const std::size_t type_size = VoxelTypeSize(result_.volume.type);
        if (const Field* endian = Find("endian")) {
            const std::string value = Lower(endian->value);
            if (value == "little") {
                result_.header.endian = Endian::kLittle;
            } else if (value == "big") {
                result_.header.endian = Endian::kBig;
            } else {
                FailField("endian",
                          "expected 'little' or 'big', got '" + Printable(endian->value) + "'");
            }
        } else if (type_size > 1 && encoding_ != Encoding::kAscii) {
            FailField("endian", "missing; required for the " + std::to_string(type_size) +
                                    "-byte type '" + VoxelTypeName(result_.volume.type) +
                                    "' with encoding '" + text + "'");
        }

        if (Find("line skip")) line_skip_ = ParseIntField("line skip", 0);
        if (Find("byte skip")) byte_skip_ = ParseIntField("byte skip", -1);
        if (byte_skip_ == -1 && encoding_ == Encoding::kAscii) {
            FailUnsupported("byte skip",
                            "-1 (data at the end of the file) is supported with encodings raw, "
                            "gzip and bzip2, not ascii");
        }

        if (const Field* data_file = Find("data file")) {
            const std::vector<std::string_view> words = Words(data_file->value);
            if (words.empty()) FailField("data file", "empty");
            if (Lower(words[0]) == "list") {
                FailUnsupported("data file", "a LIST of several data files is not supported");
            }
            if (words.size() >= 4 && words[0].find('%') != std::string_view::npos) {
                FailUnsupported("data file", "a numbered series of data files ('" +
                                                 Printable(data_file->value) +
                                                 "') is not supported");
            }
            const fs::path name(data_file->value);
            data_path_ =
                (name.is_absolute() ? name : path_.parent_path() / name).lexically_normal();
            result_.header.data_file = data_path_;
            if (options_.confine_data_files) RequireInHeaderFolder(data_file->value);
        }
    }

    // Checks one value per axis in each per-axis field that does not affect the voxels.
    void InterpretPerAxisFields() {
        for (std::string_view name : {"thicknesses", "axis mins", "axis maxs"}) {
            const Field* field = Find(name);
            if (!field) continue;
            const std::vector<std::string_view> words = Words(field->value);
            const bool ok = int(words.size()) == dimension_ &&
                            std::all_of(words.begin(), words.end(),
                                        [](std::string_view w) { return ParseDouble(w); });
            if (!ok) {
                FailField(name, "expected " + std::to_string(dimension_) + " numbers, got '" +
                                    Printable(field->value) + "'");
            }
        }
        for (std::string_view name : {"labels", "units"}) {
            if (const Field* field = Find(name)) {
                const std::optional<std::vector<std::string>> strings =
                    ParseQuotedStrings(field->value);
                if (!strings || int(strings->size()) != dimension_) {
                    FailField(name, "expected " + std::to_string(dimension_) +
                                        " quoted strings, got '" + Printable(field->value) + "'");
                }
            }
        }
        if (const Field* field = Find("centers")) {
            const std::vector<std::string_view> words = Words(field->value);
            const bool ok = int(words.size()) == dimension_ &&
                            std::all_of(words.begin(), words.end(), [](std::string_view w) {
                                return std::find(std::begin(kCenterNames), std::end(kCenterNames),
                                                 Lower(w)) != std::end(kCenterNames);
                            });
            if (!ok) {
                FailField("centers", "expected " + std::to_string(dimension_) +
                                         " of cell, node or none, got '" + Printable(field->value) +
                                         "'");
            }
        }
        if (const Field* field = Find("kinds")) {
            const std::vector<std::string_view> words = Words(field->value);
            if (int(words.size()) != dimension_) {
                FailField("kinds", "expected " + std::to_string(dimension_) + " kinds, got '" +
                                       Printable(field->value) + "'");
            }
        }
    }

    // Decides which axes are the grid's: all of a 1- to 3-D file's; of a 4-D file's, the last
    // three, and the first must be marked as holding channels (a kind that is not a domain, or the
    // space direction "none"), since NRRD files of other tools put time or vector components
    // there too, in either order. A 4-D file whose first axis is not so marked but whose last is,
    // with one sample (a scalar volume with a time or component axis, as pynrrd's and ITK's
    // files have), is the first three axes' one channel.
    void InterpretAxisKinds() {
        // As written (for messages) and lowercase (for comparisons).
        std::vector<std::string> written(std::size_t(dimension_), "???");
        if (const Field* field = Find("kinds")) {
            const std::vector<std::string_view> words = Words(field->value);
            written.assign(words.begin(), words.end());
        }
        std::vector<std::string> kinds;
        for (const std::string& kind : written) kinds.push_back(Lower(kind));
        if (dimension_ == 4) {
            const Field* directions = Find("space directions");
            const std::vector<std::string_view> vectors =
                directions ? SplitVectors(directions->value) : std::vector<std::string_view>{};
            // Whether axis a may be spatial: a spatial kind (or none), and a direction unless
            // the file gives none.
            const auto maybe_spatial = [&](std::size_t a) {
                const std::string& k = kinds[a];
                const bool spatial_kind =
                    k == "domain" || k == "space" || k == "time" || k == "???" || k == "none";
                const bool directed = a < vectors.size() && Lower(vectors[a]) != "none";
                return spatial_kind && (!directions || directed);
            };
            if (maybe_spatial(0) && !maybe_spatial(3) && sizes_[3] == 1) {
                channel_axis_ = 3;
            } else if (maybe_spatial(0)) {
                FailUnsupported("kinds",
                                "axis 0 of a 4-D file must hold the channels and be marked as "
                                "not spatial, by a kind such as 'list' (kinds: list domain domain "
                                "domain) or the space direction 'none'; its kind is '" +
                                    Printable(written[0]) + "'" +
                                    (maybe_spatial(3) ? ""
                                                      : " (axis 3 is marked so, but has " +
                                                            std::to_string(sizes_[3]) +
                                                            " samples: only one may follow the "
                                                            "grid)"));
            } else {
                const bool directed = !vectors.empty() && Lower(vectors[0]) != "none";
                if (directed) {
                    FailField("space directions",
                              "axis 0 has kind '" + Printable(written[0]) +
                                  "', which is not spatial, but the space direction '" +
                                  Printable(vectors[0]) + "' (a non-spatial axis has 'none')");
                }
                channel_axis_ = 0;
            }
            if (channel_count() > std::uint64_t(kMaxNrrdChannels)) {
                FailUnsupported("sizes", std::to_string(channel_count()) +
                                             " channels on axis 0; at most " +
                                             std::to_string(kMaxNrrdChannels) + " are supported");
            }
        }
        for (int i = spatial_begin(); i < spatial_end(); ++i) {
            if (std::find(std::begin(kScalarKinds), std::end(kScalarKinds),
                          kinds[std::size_t(i)]) == std::end(kScalarKinds)) {
                FailUnsupported("kinds",
                                "axis " + std::to_string(i) + " has kind '" +
                                    Printable(written[std::size_t(i)]) +
                                    "': only scalar volumes are supported yet (axes "
                                    "of kind domain, space, time or none" +
                                    (dimension_ == 4 ? ", besides the channel axis 0)" : ")"));
            }
        }
        VolumeGeometry& geometry = result_.volume.geometry;
        for (int i = spatial_begin(); i < spatial_end(); ++i) {
            geometry.size[i - spatial_begin()] = int(sizes_[std::size_t(i)]);
        }
    }

    // The channel names of a 4-D file with channels on axis 0, from the key/value kChannelsKey or
    // else numbered; any other file's one channel is geo.
    void InterpretChannelNames() {
        if (channel_axis_ != 0) {
            channel_names_ = {"geo"};
            return;
        }
        const std::string where = "key '" + std::string(kChannelsKey) + "'";
        const std::string* value = nullptr;
        for (const auto& [key, text] : result_.header.key_values) {
            if (key != kChannelsKey) continue;
            if (value) Fail(where, "given twice");
            value = &text;
        }
        if (!value) {
            for (std::uint64_t c = 0; c < channel_count(); ++c) {
                channel_names_.push_back("channel" + std::to_string(c));
            }
            return;
        }
        std::optional<std::vector<std::string>> names = ParseQuotedStrings(*value);
        if (!names || names->size() != channel_count()) {
            Fail(where, "expected " + std::to_string(channel_count()) +
                            " quoted channel names (one per sample of axis 0), got '" +
                            Printable(*value) + "'");
        }
        for (std::size_t c = 0; c < names->size(); ++c) {
            const std::string& name = (*names)[c];
            if (const char* problem = ChannelNameProblem(name)) {
                Fail(where, "channel " + std::to_string(c) + " has an invalid name '" +
                                Printable(name) + "': " + problem);
            }
            if (std::find(names->begin(), names->begin() + std::ptrdiff_t(c), name) !=
                names->begin() + std::ptrdiff_t(c)) {
                Fail(where, "the channel name '" + Printable(name) + "' is given twice");
            }
        }
        channel_names_ = std::move(*names);
    }

    // The "..." strings (with \" escapes) in `text`, or nullopt if it is not such a list.
    static std::optional<std::vector<std::string>> ParseQuotedStrings(std::string_view text) {
        std::vector<std::string> strings;
        std::size_t i = 0;
        for (;;) {
            i = text.find_first_not_of(kWhitespace, i);
            if (i == std::string_view::npos) return strings;
            if (text[i] != '"') return std::nullopt;
            std::string s;
            for (++i; i < text.size() && text[i] != '"'; ++i) {
                if (text[i] == '\\' && i + 1 < text.size()) ++i;
                s += text[i];
            }
            if (i >= text.size()) return std::nullopt;
            ++i;
            strings.push_back(std::move(s));
        }
    }

    // Parses "(x,y,z)" with `components` finite numbers.
    std::optional<glm::dvec3> ParseVector(std::string_view text, int components) const {
        text = Trim(text);
        if (text.size() < 2 || text.front() != '(' || text.back() != ')') return std::nullopt;
        text = text.substr(1, text.size() - 2);
        glm::dvec3 v(0.0);
        int n = 0;
        for (;;) {
            const std::size_t comma = text.find(',');
            const std::optional<double> value = ParseDouble(Trim(text.substr(0, comma)));
            if (!value || !std::isfinite(*value) || n >= components) return std::nullopt;
            v[n++] = *value;
            if (comma == std::string_view::npos) break;
            text.remove_prefix(comma + 1);
        }
        if (n != components) return std::nullopt;
        return v;
    }

    int InterpretSpaceDimension() const {
        int space_dimension = 0;
        if (const Field* space = Find("space")) {
            const std::string name = Lower(Trim(space->value));
            const auto known = std::find_if(
                std::begin(kSpaceNames), std::end(kSpaceNames),
                [&](const SpaceName& s) { return s.name == name || s.abbreviation == name; });
            if (known == std::end(kSpaceNames)) {
                FailField("space", "unknown space '" + Printable(space->value) + "'");
            }
            space_dimension = known->dimension;
        }
        if (Find("space dimension")) {
            const std::int64_t value = ParseIntField("space dimension", 1);
            if (space_dimension && value != space_dimension) {
                FailField("space dimension", std::to_string(value) +
                                                 " contradicts field 'space' ('" +
                                                 Printable(Require("space")) + "')");
            }
            space_dimension = int(std::min<std::int64_t>(value, INT_MAX));
        }
        if (space_dimension > 3) {
            FailUnsupported(Find("space") ? "space" : "space dimension",
                            std::to_string(space_dimension) +
                                "-D space (e.g. with time) is not supported: volumes live in 3-D");
        }
        return space_dimension;
    }

    void InterpretGeometry() {
        const int space_dimension = InterpretSpaceDimension();

        std::vector<double> spacings(std::size_t(dimension_), std::nan(""));
        if (const Field* field = Find("spacings")) {
            const std::vector<std::string_view> words = Words(field->value);
            bool ok = int(words.size()) == dimension_;
            for (std::size_t i = 0; ok && i < words.size(); ++i) {
                const std::optional<double> value = ParseDouble(words[i]);
                ok = value && !std::isinf(*value) && *value != 0.0;
                if (ok) spacings[i] = *value;
            }
            if (!ok) {
                FailField("spacings", "expected " + std::to_string(dimension_) +
                                          " non-zero finite numbers (or nan), got '" +
                                          Printable(field->value) + "'");
            }
        }

        // Columns of the index-to-space matrix: direction times spacing of each axis.
        glm::dmat3 columns(1.0);
        const Field* directions = Find("space directions");
        if (directions) {
            if (space_dimension == 0) {
                FailField("space directions",
                          "needs field 'space' or 'space dimension' to give the vector length");
            }
            if (space_dimension < spatial_end() - spatial_begin()) {
                FailField("space directions", std::to_string(spatial_end() - spatial_begin()) +
                                                  " axes cannot be independent in a " +
                                                  std::to_string(space_dimension) + "-D space");
            }
            const std::vector<std::string_view> vectors = SplitVectors(directions->value);
            if (int(vectors.size()) != dimension_) {
                FailField("space directions", "expected " + std::to_string(dimension_) +
                                                  " vectors, got '" + Printable(directions->value) +
                                                  "'");
            }
            // The channel axis has direction "none" (InterpretAxisKinds checked it).
            for (int i = spatial_begin(); i < spatial_end(); ++i) {
                if (Lower(vectors[std::size_t(i)]) == "none") {
                    FailUnsupported("space directions",
                                    "axis " + std::to_string(i) +
                                        " is not spatial ('none'): only scalar volumes are "
                                        "supported yet");
                }
                const std::optional<glm::dvec3> v =
                    ParseVector(vectors[std::size_t(i)], space_dimension);
                if (!v || glm::length(*v) == 0.0) {
                    FailField("space directions", "axis " + std::to_string(i) +
                                                      ": expected a non-zero vector of " +
                                                      std::to_string(space_dimension) +
                                                      " finite numbers like (1,0,0), "
                                                      "got '" +
                                                      Printable(vectors[std::size_t(i)]) + "'");
                }
                if (!std::isnan(spacings[std::size_t(i)])) {
                    FailField("spacings", "axis " + std::to_string(i) +
                                              " has both a spacing and a space direction; NRRD "
                                              "allows only one");
                }
                columns[i - spatial_begin()] = *v;
            }
            CompleteAxes(columns);
        } else {
            for (int i = spatial_begin(); i < spatial_end(); ++i) {
                const double s = spacings[std::size_t(i)];
                const int a = i - spatial_begin();
                if (!std::isnan(s)) columns[a][a] = s;  // negative spacing: the axis runs backwards
            }
        }

        VolumeGeometry& geometry = result_.volume.geometry;
        for (int i = 0; i < 3; ++i) {
            const double length = glm::length(columns[i]);
            geometry.spacing[i] = float(length);
            geometry.axes[i] = glm::vec3(columns[i] / length);
        }
        if (std::abs(glm::determinant(glm::dmat3(geometry.axes))) < 1e-6) {
            FailField("space directions", "the axis directions are (nearly) linearly dependent");
        }

        if (const Field* origin = Find("space origin")) {
            if (space_dimension == 0) {
                FailField("space origin",
                          "needs field 'space' or 'space dimension' to give the vector length");
            }
            const std::optional<glm::dvec3> v = ParseVector(origin->value, space_dimension);
            if (!v) {
                FailField("space origin", "expected a vector of " +
                                              std::to_string(space_dimension) +
                                              " finite numbers like (0,0,0), got '" +
                                              Printable(origin->value) + "'");
            }
            geometry.origin = glm::vec3(*v);
        }
    }

    // Splits "space directions" into its items: "(...)" vectors and "none".
    static std::vector<std::string_view> SplitVectors(std::string_view text) {
        std::vector<std::string_view> items;
        std::size_t i = 0;
        while ((i = text.find_first_not_of(kWhitespace, i)) != std::string_view::npos) {
            const std::size_t end = text[i] == '('
                                        ? std::min(text.find(')', i), text.size() - 1) + 1
                                        : std::min(text.find_first_of(kWhitespace, i), text.size());
            items.push_back(text.substr(i, end - i));
            i = end;
        }
        return items;
    }

    // Gives the axes a 1-D or 2-D grid lacks unit directions perpendicular to the given ones, so
    // the geometry stays invertible (the extra axes have one sample, so only their direction
    // matters).
    void CompleteAxes(glm::dmat3& columns) const {
        if (dimension_ == 1) {
            const glm::dvec3 a = glm::normalize(columns[0]);
            const glm::dvec3 m = glm::abs(a);
            const glm::dvec3 least = m.x <= m.y && m.x <= m.z ? glm::dvec3(1, 0, 0)
                                     : m.y <= m.z             ? glm::dvec3(0, 1, 0)
                                                              : glm::dvec3(0, 0, 1);
            columns[1] = glm::normalize(glm::cross(a, least));
        }
        if (dimension_ <= 2) {
            const glm::dvec3 normal = glm::cross(columns[0], columns[1]);
            if (glm::length(normal) == 0.0) {
                FailField("space directions", "the axis directions are linearly dependent");
            }
            columns[2] = glm::normalize(normal);
        }
    }

    std::string DataWhere() const {
        return data_path_.empty() ? std::string("data") : "data file '" + data_path_.string() + "'";
    }

    std::string SizesText() const {
        return "field 'sizes' (" + Printable(Require("sizes")) + ") of type '" +
               VoxelTypeName(result_.volume.type) + "' needs " + std::to_string(data_bytes_) +
               " bytes";
    }

    void ReadData() {
        std::filebuf data_file;
        std::streambuf* in = &file_;
        fs::path data_path = path_;
        std::uint64_t position = header_bytes_;
        if (!data_path_.empty()) {
            std::error_code status_error;
            const fs::file_status status = fs::status(data_path_, status_error);
            errno = 0;
            if (!fs::exists(status) || fs::is_directory(status) ||
                !data_file.open(data_path_, std::ios::in | std::ios::binary)) {
                FailField("data file", "cannot open '" + data_path_.string() + "': " +
                                           (!fs::exists(status)        ? "no such file"
                                            : fs::is_directory(status) ? "it is a directory"
                                                                       : ErrnoText()));
            }
            in = &data_file;
            data_path = data_path_;
            position = 0;
        }
        std::error_code error;
        const std::uint64_t file_size = fs::file_size(data_path, error);
        if (error) Fail(DataWhere(), "cannot get its size: " + error.message());

        for (std::int64_t i = 0; i < line_skip_; ++i) {
            int c;
            while ((c = in->sbumpc()) != std::char_traits<char>::eof() && c != '\n') ++position;
            if (c == std::char_traits<char>::eof()) {
                FailField("line skip", "the data ends after " + std::to_string(i) + " of the " +
                                           std::to_string(line_skip_) + " lines to skip");
            }
            ++position;
        }
        const std::uint64_t available = file_size > position ? file_size - position : 0;

        switch (encoding_) {
            case Encoding::kRaw:
                ReadRawData(*in, available);
                break;
            case Encoding::kGzip:
                ReadCompressedData<GzipCodec>(*in, available);
                break;
            case Encoding::kBzip2:
                ReadCompressedData<Bzip2Codec>(*in, available);
                break;
            case Encoding::kAscii:
                ReadAsciiData(*in, available);
                break;
        }
        if (encoding_ != Encoding::kAscii && !IsNative(result_.header.endian)) {
            SwapBytes(result_.volume.data.data(), result_.volume.data.size(),
                      VoxelTypeSize(result_.volume.type));
        }
    }

    void Skip(std::streambuf& in, std::uint64_t bytes) const {
        if (bytes && in.pubseekoff(std::streamoff(bytes), std::ios::cur, std::ios::in) ==
                         std::streampos(std::streamoff(-1))) {
            Fail(DataWhere(), "cannot seek past the skipped bytes");
        }
    }

    void ReadRawData(std::streambuf& in, std::uint64_t available) {
        std::uint64_t skip = std::uint64_t(std::max<std::int64_t>(byte_skip_, 0));
        if (byte_skip_ == -1) {
            if (available < data_bytes_) {
                Fail(DataWhere(), "truncated: " + std::to_string(available) +
                                      " bytes of data, but " + SizesText());
            }
            skip = available - data_bytes_;
        } else if (skip > available) {
            FailField("byte skip", "skips " + std::to_string(skip) + " bytes, but only " +
                                       std::to_string(available) + " follow");
        }
        available -= skip;
        if (available < data_bytes_) {
            Fail(DataWhere(),
                 "truncated: " + std::to_string(available) + " bytes of data, but " + SizesText());
        }
        if (available > data_bytes_) {
            Fail(DataWhere(), "too long: " + std::to_string(available) + " bytes of data, but " +
                                  SizesText() +
                                  " (for data at the end of a longer file use 'byte skip: -1')");
        }
        Skip(in, skip);
        result_.volume.data.resize(data_bytes_);
        std::uint64_t done = 0;
        while (done < data_bytes_) {
            const std::streamsize want = std::streamsize(std::min<std::uint64_t>(
                data_bytes_ - done, std::uint64_t(std::numeric_limits<int>::max())));
            const std::streamsize got =
                in.sgetn(reinterpret_cast<char*>(result_.volume.data.data()) + done, want);
            if (got <= 0) {
                Fail(DataWhere(), "read failed after " + std::to_string(done) + " of " +
                                      std::to_string(data_bytes_) + " bytes");
            }
            done += std::uint64_t(got);
        }
    }

    // Compressed data: the byte skip counts decompressed bytes, and -1 takes the data from the
    // end of the decompressed stream (as Teem does).
    template <class Codec>
    void ReadCompressedData(std::streambuf& in, std::uint64_t available) {
        const std::string name(Codec::kName);
        const std::uint64_t skip = std::uint64_t(std::max<std::int64_t>(byte_skip_, 0));
        const std::uint64_t needed = skip + data_bytes_;
        if (needed > 1024 && available < (needed - 1024) / Codec::kMaxRatio) {
            Fail(DataWhere(), "truncated: " + std::to_string(available) + " bytes of " + name +
                                  " data cannot hold the " + std::to_string(needed) +
                                  " bytes that " + SizesText() +
                                  (skip ? " after the byte skip" : ""));
        }
        DecompressStream<Codec> stream(in, path_, DataWhere());
        result_.volume.data.resize(data_bytes_);
        std::byte* const data = result_.volume.data.data();
        if (byte_skip_ == -1) {
            // The data's bytes as a ring, overwritten until the stream ends, then turned so
            // that its oldest byte comes first.
            std::uint64_t total = 0;
            for (std::size_t got = 1; got > 0; total += got) {
                const std::size_t at = std::size_t(total % data_bytes_);
                got = stream.Read(
                    data + at, std::size_t(std::min<std::uint64_t>(data_bytes_ - at, kChunkBytes)));
            }
            if (total < data_bytes_) {
                Fail(DataWhere(), "truncated: the " + name + " data holds " +
                                      std::to_string(total) + " bytes, but " + SizesText());
            }
            std::rotate(data, data + total % data_bytes_, data + data_bytes_);
            return;
        }
        std::vector<std::byte> scratch(
            std::min<std::uint64_t>(std::max<std::uint64_t>(skip, 1), kChunkBytes));
        for (std::uint64_t skipped = 0; skipped < skip;) {
            const std::size_t got =
                stream.Read(scratch.data(),
                            std::size_t(std::min<std::uint64_t>(skip - skipped, scratch.size())));
            if (got == 0) {
                FailField("byte skip", "skips " + std::to_string(skip) + " bytes, but the " + name +
                                           " data holds only " + std::to_string(skipped));
            }
            skipped += got;
        }
        const std::size_t got = stream.Read(data, data_bytes_);
        if (got < data_bytes_) {
            Fail(DataWhere(), "truncated: the " + name + " data holds " + std::to_string(got) +
                                  " bytes, but " + SizesText());
        }
        if (stream.Read(scratch.data(), 1) != 0) {
            Fail(DataWhere(), "too long: the " + name + " data holds more than " +
                                  std::to_string(data_bytes_) + " bytes, but " + SizesText() +
                                  " (for data at the end of the stream use 'byte skip: -1')");
        }
    }

    // Reads the next value of ascii data (separated by whitespace or commas); empty at the end.
    std::string NextToken(std::streambuf& in) const {
        std::string token;
        for (int c; (c = in.sbumpc()) != std::char_traits<char>::eof();) {
            const bool separator = c == ',' || kWhitespace.find(char(c)) != std::string_view::npos;
            if (separator) {
                if (!token.empty()) break;
                continue;
            }
            token += char(c);
            if (token.size() > kMaxAsciiToken) {
                Fail(DataWhere(), "ascii value longer than " + std::to_string(kMaxAsciiToken) +
                                      " characters: '" + Printable(token) + "'");
            }
        }
        return token;
    }

    template <class T>
    bool ParseAscii(const std::string& token, std::byte* out) const {
        T value;
        if constexpr (std::is_floating_point_v<T>) {
            std::string_view s = token;
            if (!s.empty() && s[0] == '+') s.remove_prefix(1);
            const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
            if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return false;
        } else {
            const std::optional<T> parsed = ParseInteger<T>(token);
            if (!parsed) return false;
            value = *parsed;
        }
        std::memcpy(out, &value, sizeof(T));
        return true;
    }

    void ReadAsciiData(std::streambuf& in, std::uint64_t available) {
        const std::uint64_t skip = std::uint64_t(byte_skip_);
        const std::size_t type_size = VoxelTypeSize(result_.volume.type);
        const std::uint64_t count = data_bytes_ / type_size;
        // Each value takes at least one character and one separator.
        if (skip > available || available - skip < 2 * count - 1) {
            Fail(DataWhere(), "truncated: " + std::to_string(available) +
                                  " bytes cannot hold the " + std::to_string(count) +
                                  " ascii values of field 'sizes' (" + Printable(Require("sizes")) +
                                  ")");
        }
        Skip(in, skip);
        result_.volume.data.resize(data_bytes_);
        std::byte* out = result_.volume.data.data();
        for (std::uint64_t i = 0; i < count; ++i, out += type_size) {
            const std::string token = NextToken(in);
            if (token.empty()) {
                Fail(DataWhere(), "truncated: " + std::to_string(i) +
                                      " ascii values, but field "
                                      "'sizes' (" +
                                      Printable(Require("sizes")) + ") needs " +
                                      std::to_string(count));
            }
            bool ok = false;
            switch (result_.volume.type) {
                case VoxelType::kInt8:
                    ok = ParseAscii<std::int8_t>(token, out);
                    break;
                case VoxelType::kUInt8:
                    ok = ParseAscii<std::uint8_t>(token, out);
                    break;
                case VoxelType::kInt16:
                    ok = ParseAscii<std::int16_t>(token, out);
                    break;
                case VoxelType::kUInt16:
                    ok = ParseAscii<std::uint16_t>(token, out);
                    break;
                case VoxelType::kInt32:
                    ok = ParseAscii<std::int32_t>(token, out);
                    break;
                case VoxelType::kUInt32:
                    ok = ParseAscii<std::uint32_t>(token, out);
                    break;
                case VoxelType::kFloat:
                    ok = ParseAscii<float>(token, out);
                    break;
                case VoxelType::kDouble:
                    ok = ParseAscii<double>(token, out);
                    break;
            }
            if (!ok) {
                Fail(DataWhere(), "ascii value " + std::to_string(i) + " is not a valid '" +
                                      VoxelTypeName(result_.volume.type) + "': '" +
                                      Printable(token) + "'");
            }
        }
        if (!NextToken(in).empty()) {
            Fail(DataWhere(), "more ascii values than the " + std::to_string(count) +
                                  " of field 'sizes' (" + Printable(Require("sizes")) + ")");
        }
    }

    fs::path path_;
    std::filebuf file_;
    std::uint64_t header_bytes_ = 0;  // bytes of the header file consumed so far
    std::map<std::string, Field> fields_;
    NrrdFile result_;

    int dimension_ = 0;
    std::vector<std::uint64_t> sizes_;
    std::uint64_t data_bytes_ = 0;
    Encoding encoding_ = Encoding::kRaw;
    std::int64_t line_skip_ = 0;
    std::int64_t byte_skip_ = 0;
    fs::path data_path_;  // empty for attached data

    Dimensions dimensions_;
    NrrdReadOptions options_;
    int channel_axis_ = -1;  // 0 or 3 in a 4-D file
    int spatial_begin() const { return channel_axis_ == 0 ? 1 : 0; }
    int spatial_end() const { return channel_axis_ == 3 ? 3 : dimension_; }
    std::uint64_t channel_count() const {
        return channel_axis_ < 0 ? 1 : sizes_[std::size_t(channel_axis_)];
    }
    std::vector<std::string> channel_names_;
};

std::string FormatNumber(float value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
}

std::string FormatVector(const glm::vec3& v) {
    return "(" + FormatNumber(v.x) + "," + FormatNumber(v.y) + "," + FormatNumber(v.z) + ")";
}

// Throws InvalidArgument "<what_prefix>: <what>" unless `volume` can be written.
void CheckWritable(const HostVolume& volume, const std::string& what_prefix) {
    const VolumeGeometry& g = volume.geometry;
    const auto fail = [&](const std::string& what) {
        throw InvalidArgument(what_prefix + ": " + what);
    };
    if (g.size.x < 1 || g.size.y < 1 || g.size.z < 1) fail("sizes must be positive");
    if (volume.data.size() != g.VoxelCount() * VoxelTypeSize(volume.type)) {
        fail("the volume holds " + std::to_string(volume.data.size()) +
             " bytes, its geometry needs " +
             std::to_string(g.VoxelCount() * VoxelTypeSize(volume.type)));
    }
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(g.spacing[i]) || g.spacing[i] <= 0.0f) {
            fail("spacing must be positive and finite");
        }
        if (!std::isfinite(g.origin[i])) fail("origin must be finite");
        for (int j = 0; j < 3; ++j) {
            if (!std::isfinite(g.axes[i][j])) fail("axes must be finite");
        }
    }
}

// The header of a file of voxels of `type` on the grid `g`: a 3-D volume when `channel_names` is
// empty, else a 4-D file with the channel axis first (the channels of a voxel adjacent).
std::string NrrdHeaderText(const VolumeGeometry& g, VoxelType type,
                           const std::vector<std::string>& channel_names, NrrdEncoding encoding,
                           Endian endian, const std::vector<std::string>& comments) {
    const bool channels = !channel_names.empty();
    std::string text = "NRRD0004\n";
    for (const std::string& comment : comments) {
        std::size_t begin = 0;
        for (;;) {
            const std::size_t end = std::min(comment.find('\n', begin), comment.size());
            std::string_view line = std::string_view(comment).substr(begin, end - begin);
            if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
            text += line.empty() ? "#\n" : "# " + std::string(line) + "\n";
            if (end == comment.size()) break;
            begin = end + 1;
        }
    }
    text += std::string("type: ") + VoxelTypeName(type) + "\n";
    text += channels ? "dimension: 4\n" : "dimension: 3\n";
    text += "sizes: " + (channels ? std::to_string(channel_names.size()) + " " : "") +
            std::to_string(g.size.x) + " " + std::to_string(g.size.y) + " " +
            std::to_string(g.size.z) + "\n";
    if (channels) {
        // "list": the channels are independent values, not samples along a direction.
        text += "kinds: list domain domain domain\n";
        text += "labels: \"channel\" \"\" \"\" \"\"\n";
    }
    if (g.origin == glm::vec3(0.0f) && g.axes == glm::mat3(1.0f)) {
        text += std::string("spacings: ") + (channels ? "nan " : "") + FormatNumber(g.spacing.x) +
                " " + FormatNumber(g.spacing.y) + " " + FormatNumber(g.spacing.z) + "\n";
    } else {
        text += "space dimension: 3\n";
        text += channels ? "space directions: none" : "space directions:";
        for (int i = 0; i < 3; ++i) text += " " + FormatVector(g.axes[i] * g.spacing[i]);
        text += "\nspace origin: " + FormatVector(g.origin) + "\n";
    }
    if (VoxelTypeSize(type) > 1) {
        text += endian == Endian::kLittle ? "endian: little\n" : "endian: big\n";
    }
    text += encoding == NrrdEncoding::kGzip ? "encoding: gzip\n" : "encoding: raw\n";
    if (channels) {
        text += std::string(kChannelsKey) + ":=";
        for (std::size_t c = 0; c < channel_names.size(); ++c) {
            text += (c ? " \"" : "\"") + channel_names[c] + "\"";
        }
        text += "\n";
    }
    text += "\n";
    return text;
}

// Hands the samples of `channels` (all of one type and size) to `sink` in chunks, in file order
// (the channels of a voxel, then the next voxel) and the byte order `endian`.
template <class Sink>
void ForEachChunk(std::span<const HostVolume* const> channels, Endian endian, Sink&& sink) {
    const HostVolume& first = *channels.front();
    const std::size_t type_size = VoxelTypeSize(first.type);
    if (channels.size() == 1 && (IsNative(endian) || type_size == 1)) {
        const std::byte* data = first.data.data();
        const std::size_t bytes = first.data.size();
        for (std::size_t done = 0; done < bytes; done += kChunkBytes) {
            sink(data + done, std::min(kChunkBytes, bytes - done));
        }
        return;
    }
    // Whole voxels per chunk, so every chunk starts with channel 0.
    const std::size_t voxel_bytes = type_size * channels.size();
    const std::size_t voxels = first.data.size() / type_size;
    const std::size_t chunk_voxels = kChunkBytes / voxel_bytes;
    std::vector<std::byte> chunk(std::min(chunk_voxels, voxels) * voxel_bytes);
    for (std::size_t v = 0; v < voxels; v += chunk_voxels) {
        const std::size_t n = std::min(chunk_voxels, voxels - v);
        for (std::size_t c = 0; c < channels.size(); ++c) {
            CopyStrided(channels[c]->data.data() + v * type_size, type_size,
                        chunk.data() + c * type_size, voxel_bytes, n, type_size);
        }
        if (!IsNative(endian)) SwapBytes(chunk.data(), n * voxel_bytes, type_size);
        sink(chunk.data(), n * voxel_bytes);
    }
}

void WriteGzip(io_detail::OutputFile& out, std::span<const HostVolume* const> channels,
               Endian endian, const fs::path& path) {
    z_stream stream{};
    // windowBits 15 + 16: a gzip (not zlib) wrapper, which is what NRRD readers expect.
    if (deflateInit2(&stream, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) !=
        Z_OK) {
        ThrowIoError(path, "cannot initialise zlib");
    }
    struct Ender {
        z_stream* stream;
        ~Ender() { deflateEnd(stream); }
    } ender{&stream};
    std::vector<Bytef> buffer(kChunkBytes);
    const auto pump = [&](int flush) {
        int status;
        do {
            stream.next_out = buffer.data();
            stream.avail_out = uInt(buffer.size());
            status = deflate(&stream, flush);
            if (status == Z_STREAM_ERROR) ThrowIoError(path, "gzip compression failed");
            out.Write(buffer.data(), buffer.size() - stream.avail_out);
        } while (stream.avail_out == 0 || (flush == Z_FINISH && status != Z_STREAM_END));
    };
    ForEachChunk(channels, endian, [&](const std::byte* chunk, std::size_t n) {
        stream.next_in = const_cast<Bytef*>(reinterpret_cast<const Bytef*>(chunk));
        stream.avail_in = uInt(n);
        pump(Z_NO_FLUSH);
    });
    stream.next_in = nullptr;
    stream.avail_in = 0;
    pump(Z_FINISH);
}

// Writes `header` and the samples of `channels` to `path` through a temporary file.
void WriteNrrdFile(const fs::path& path, const std::string& header,
                   std::span<const HostVolume* const> channels, NrrdEncoding encoding,
                   Endian endian) {
    WriteFileAtomically(path, [&](const fs::path& temp) {
        io_detail::OutputFile out(temp, path);
        out.Write(header);
        if (encoding == NrrdEncoding::kGzip) {
            WriteGzip(out, channels, endian, path);
        } else {
            ForEachChunk(channels, endian,
                         [&](const std::byte* chunk, std::size_t n) { out.Write(chunk, n); });
        }
        out.Close();
    });
}

}  // namespace

NrrdFile ReadNrrd(const std::filesystem::path& path, const NrrdReadOptions& options) {
    return NrrdReader(path, NrrdReader::kVolume, options).Read();
}

std::vector<std::pair<std::string, HostVolume>> ReadNrrdChannels(const std::filesystem::path& path,
                                                                 NrrdHeader* header,
                                                                 const NrrdReadOptions& options) {
    NrrdReader reader(path, NrrdReader::kChannels, options);
    NrrdFile file = reader.Read();
    if (header) *header = std::move(file.header);
    const std::vector<std::string>& names = reader.channel_names();
    std::vector<std::pair<std::string, HostVolume>> channels;
    if (names.size() == 1) {
        channels.emplace_back(names[0], std::move(file.volume));
        return channels;
    }
    const std::size_t type_size = VoxelTypeSize(file.volume.type);
    const std::size_t voxels = file.volume.geometry.VoxelCount();
    for (std::size_t c = 0; c < names.size(); ++c) {
        HostVolume volume;
        volume.geometry = file.volume.geometry;
        volume.type = file.volume.type;
        volume.data.resize(voxels * type_size);
        CopyStrided(file.volume.data.data() + c * type_size, type_size * names.size(),
                    volume.data.data(), type_size, voxels, type_size);
        channels.emplace_back(names[c], std::move(volume));
    }
    return channels;
}

void WriteNrrd(const std::filesystem::path& path, const HostVolume& volume, NrrdEncoding encoding,
               Endian endian, const std::vector<std::string>& comments) {
    CheckWritable(volume, "WriteNrrd " + path.string());
    const HostVolume* const channels[] = {&volume};
    WriteNrrdFile(path,
                  NrrdHeaderText(volume.geometry, volume.type, {}, encoding, endian, comments),
                  channels, encoding, endian);
}

void WriteNrrdChannels(const std::filesystem::path& path,
                       const std::vector<std::pair<std::string, HostVolume>>& channels,
                       NrrdEncoding encoding, Endian endian,
                       const std::vector<std::string>& comments) {
    const std::string prefix = "WriteNrrdChannels " + path.string();
    if (channels.empty()) throw InvalidArgument(prefix + ": no channels");
    if (channels.size() > std::size_t(kMaxNrrdChannels)) {
        throw InvalidArgument(prefix + ": " + std::to_string(channels.size()) +
                              " channels, at most " + std::to_string(kMaxNrrdChannels) +
                              " are allowed");
    }
    const HostVolume& first = channels.front().second;
    std::vector<std::string> names;
    std::vector<const HostVolume*> volumes;
    for (const auto& [name, volume] : channels) {
        const std::string where = prefix + ": channel '" + Printable(name) + "'";
        if (const char* problem = ChannelNameProblem(name)) {
            throw InvalidArgument(where + ": invalid name: " + problem);
        }
        if (std::find(names.begin(), names.end(), name) != names.end()) {
            throw InvalidArgument(where + ": the name is given twice");
        }
        CheckWritable(volume, where);
        const VolumeGeometry& g = volume.geometry;
        const VolumeGeometry& want = first.geometry;
        if (volume.type != first.type) {
            throw InvalidArgument(where + ": type '" + VoxelTypeName(volume.type) +
                                  "' differs from the first channel's '" +
                                  VoxelTypeName(first.type) + "'");
        }
        if (g.size != want.size || g.spacing != want.spacing || g.origin != want.origin ||
            g.axes != want.axes) {
            throw InvalidArgument(where +
                                  ": its geometry (sizes, spacing, origin or axes) differs from "
                                  "the first channel's");
        }
        names.push_back(name);
        volumes.push_back(&volume);
    }
    WriteNrrdFile(path,
                  NrrdHeaderText(first.geometry, first.type, names, encoding, endian, comments),
                  volumes, encoding, endian);
}

}  // namespace volart
