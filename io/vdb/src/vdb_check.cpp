// Checks a .vdb file's structure before OpenVDB parses it: every size OpenVDB would allocate from,
// against the bytes the file holds. OpenVDB 10 allocates strings, metadata values, node tables and
// compressed blocks at the sizes a file states, before it reads them (and reads past a truncated
// stream with sizes it never set), so a damaged 7 KB file can make it ask for gigabytes. This walks
// what File::open, readAllGridMetadata and readGrid read, in their order, without allocating from
// the file: the header, the file's metadata, the grid descriptors and, for each grid, its
// compression flags, metadata, transform, tree topology and leaf buffers. docs/errors.md states the
// bound that follows.
#include "vdb_check.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <tuple>
#include <vector>

#include "loopfield/error.hpp"

namespace loopfield::io::detail {
namespace {

// The file versions checked: OpenVDB 7 to 10 write 222 to 224 (per-grid compression, node metadata).
constexpr std::uint32_t kOldestVersion = 222, kNewestVersion = 224;
// io::Compression flags.
constexpr std::uint32_t kZip = 1, kActiveMask = 2, kBlosc = 4;

class Reader {
public:
    explicit Reader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
        if (!in_) return;
        in_.seekg(0, std::ios::end);
        size_ = std::uint64_t(in_.tellg());
        in_.seekg(0);
    }
    bool opened() const { return bool(in_); }
    std::uint64_t size() const { return size_; }
    std::uint64_t at() const { return at_; }
    std::uint64_t left() const { return size_ - at_; }

    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw Error(path_ + ": OpenVDB could not read the file (before it parsed it: " + where + " " + what +
                    ", at byte " + std::to_string(at_) + " of " + std::to_string(size_) + ")");
    }
    // `count` bytes must be left in the file for `where`.
    void need(std::uint64_t count, const std::string& where) const {
        if (count > left())
            fail(where, "claims " + std::to_string(count) + " bytes, the file holds " + std::to_string(left()) +
                            " more");
    }
    void read(void* out, std::size_t count, const std::string& where) {
        need(count, where);
        in_.seekg(std::streamoff(at_));
        in_.read(static_cast<char*>(out), std::streamsize(count));
        if (!in_) fail(where, "could not be read");
        at_ += count;
    }
    template <class T>
    T value(const std::string& where) {
        T v;
        read(&v, sizeof v, where);
        return v;
    }
    void skip(std::uint64_t count, const std::string& where) {
        need(count, where);
        at_ += count;
    }
    void seek(std::uint64_t to, const std::string& where) {
        if (to > size_) fail(where, "points to byte " + std::to_string(to) + ", past the end");
        at_ = to;
    }
    // A string: uint32 length, then its bytes (OpenVDB's readString allocates the length first).
    std::string string(const std::string& where, std::uint32_t longest = 1u << 20) {
        const std::uint32_t n = value<std::uint32_t>(where + "'s length");
        need(n, where);
        if (n > longest) fail(where, "is " + std::to_string(n) + " bytes long, more than " + std::to_string(longest));
        std::string s(n, '\0');
        if (n) read(&s[0], n, where);
        return s;
    }

private:
    std::string path_;
    std::ifstream in_;
    std::uint64_t size_ = 0, at_ = 0;
};

// ---- metadata ----

std::uint32_t fixed_metadata_size(const std::string& type) {
    static const std::map<std::string, std::uint32_t> sizes = {
        {"bool", 1},       {"int32", 4},      {"float", 4},   {"ptidx32", 4},       {"ptdataidx32", 4},
        {"int64", 8},      {"double", 8},     {"ptidx64", 8}, {"ptdataidx64", 8},   {"vec2i", 8},
        {"vec2s", 8},      {"vec3i", 12},     {"vec3s", 12},  {"vec2d", 16},        {"vec4i", 16},
        {"vec4s", 16},     {"vec3d", 24},     {"vec4d", 32},  {"mat4s", 64},        {"mat4d", 128}};
    const auto it = sizes.find(type);
    return it == sizes.end() ? 0 : it->second;
}

// A Blosc chunk's header: what it decompresses to and its own size, against what is expected.
void check_blosc_header(Reader& r, std::uint64_t chunk, std::uint64_t expected, bool padded, const std::string& where) {
    if (chunk < 16) r.fail(where, "is a Blosc chunk of " + std::to_string(chunk) + " bytes, less than its 16-byte header");
    std::array<unsigned char, 16> h{};
    const std::uint64_t start = r.at();
    r.read(h.data(), h.size(), where);
    auto u32 = [&](int at) {
        return std::uint32_t(h[std::size_t(at)]) | std::uint32_t(h[std::size_t(at) + 1]) << 8 |
               std::uint32_t(h[std::size_t(at) + 2]) << 16 | std::uint32_t(h[std::size_t(at) + 3]) << 24;
    };
    const std::uint32_t nbytes = u32(4), cbytes = u32(12);
    if (nbytes != expected && !(padded && nbytes == 128 && expected <= 128))
        r.fail(where, "decompresses to " + std::to_string(nbytes) + " bytes, not the " + std::to_string(expected) +
                          " it holds");
    if (cbytes > chunk)
        r.fail(where, "is a Blosc chunk of " + std::to_string(cbytes) + " bytes inside " + std::to_string(chunk));
    r.seek(start + chunk, where);
}

// io::DelayedLoadMetadata's value: per-leaf mask bytes and compressed sizes, each raw or Blosc.
// Returns the leaves it holds a mask for (OpenVDB's delayed loading reads the mask of leaf i there).
std::uint64_t check_delayed_load(Reader& r, std::uint32_t bytes, const std::string& where) {
    if (bytes == 0) return 0;
    const std::uint64_t end = r.at() + bytes;
    r.need(bytes, where);
    const std::uint32_t count = r.value<std::uint32_t>(where + "'s count");
    if (count > r.left() / 9 + 128) r.fail(where, "counts " + std::to_string(count) + " leaves, more than the file holds");
    const std::uint32_t mask_bytes = r.value<std::uint32_t>(where + "'s mask size");
    if (mask_bytes > 0) check_blosc_header(r, mask_bytes, count, true, where + "'s masks");
    else r.skip(count, where + "'s masks");
    const std::uint32_t size_bytes = r.value<std::uint32_t>(where + "'s compressed sizes size");
    if (size_bytes == 0xffffffffu) {
    } else if (size_bytes > 0) {
        check_blosc_header(r, size_bytes, std::uint64_t(count) * 8, true, where + "'s compressed sizes");
    } else {
        r.skip(std::uint64_t(count) * 8, where + "'s compressed sizes");
    }
    if (r.at() > end) r.fail(where, "runs past its " + std::to_string(bytes) + " bytes");
    r.seek(end, where);
    return count;
}

// What a grid's metadata decides about reading its tree.
struct GridMetadata {
    std::int64_t delayed = -1;  // the leaves a delayed-load table covers; -1: none
    bool half = false;          // "is_saved_as_half_float": the tree's real values are saved as half floats
};

GridMetadata check_metadata(Reader& r, const std::string& where) {
    GridMetadata found;
    const std::uint32_t count = r.value<std::uint32_t>(where + " count");
    if (count > r.left() / 12) r.fail(where, "counts " + std::to_string(count) + " entries, more than the file holds");
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::string name = r.string(where + " entry " + std::to_string(i) + "'s name");
        const std::string what = where + " '" + name + "'";
        const std::string type = r.string(what + "'s type name");
        const std::uint32_t bytes = r.value<std::uint32_t>(what + "'s value size");
        r.need(bytes, what + "'s value");
        // OpenVDB takes the tree's half floats from this entry (the descriptor's name only until then).
        if (name == "is_saved_as_half_float" && type != "bool")
            r.fail(what, "is of type " + type + ", not bool");
        if (const std::uint32_t fixed = fixed_metadata_size(type)) {
            // OpenVDB reads sizeof(T) whatever the size says: anything else puts the stream out of step.
            if (bytes != fixed)
                r.fail(what, "of type " + type + " has a value of " + std::to_string(bytes) + " bytes, not " +
                                 std::to_string(fixed));
            if (type == "bool") {  // read into a bool, as the tiles' states
                const std::uint8_t value = r.value<std::uint8_t>(what);
                if (value > 1) r.fail(what, "of type bool is " + std::to_string(value) + ", not 0 or 1");
                if (name == "is_saved_as_half_float") found.half = value != 0;
            } else {
                r.skip(bytes, what);
            }
        } else if (type == "__delayedload") {
            found.delayed = std::int64_t(check_delayed_load(r, bytes, what));
        } else {  // string, and types OpenVDB does not know: read as that many bytes
            r.skip(bytes, what);
        }
    }
    return found;
}

// ---- transform ----

void check_map(Reader& r, const std::string& where, int depth) {
    const std::string type = r.string(where + "'s map type", 256);
    if (type == "AffineMap" || type == "UnitaryMap") r.skip(128, where);
    else if (type == "ScaleMap" || type == "UniformScaleMap") r.skip(120, where);
    else if (type == "TranslationMap") r.skip(24, where);
    else if (type == "ScaleTranslateMap" || type == "UniformScaleTranslateMap") r.skip(144, where);
    else if (type == "NonlinearFrustumMap") {
        if (depth > 2) r.fail(where, "nests frustum maps more than twice");
        r.skip(48 + 8 + 8, where);  // the box, taper and depth
        check_map(r, where + "'s second map", depth + 1);
    } else {
        r.fail(where, "has the map type '" + type + "', which OpenVDB does not read");
    }
}

// ---- the tree ----

struct GridType {
    std::uint32_t value_size = 0;  // bytes per value in the file at full precision
    bool real = false;             // float, double or float vectors: saved as half with _HalfFloat
    bool half = false;
};

// "Tree_vec3s_5_4_3" (optionally with "_HalfFloat"): the value type of the standard node configuration.
bool parse_grid_type(std::string type, GridType& g) {
    const std::string suffix = "_HalfFloat";
    if (type.size() > suffix.size() && type.compare(type.size() - suffix.size(), suffix.size(), suffix) == 0) {
        g.half = true;
        type.resize(type.size() - suffix.size());
    }
    static const std::map<std::string, std::pair<std::uint32_t, bool>> types = {
        {"Tree_float_5_4_3", {4, true}},  {"Tree_double_5_4_3", {8, true}}, {"Tree_int32_5_4_3", {4, false}},
        {"Tree_int64_5_4_3", {8, false}}, {"Tree_vec3i_5_4_3", {12, false}}, {"Tree_vec3s_5_4_3", {12, true}},
        {"Tree_vec3d_5_4_3", {24, true}}};
    const auto it = types.find(type);
    if (it == types.end()) return false;
    g.value_size = it->second.first;
    g.real = it->second.second;
    if (g.half && !g.real) g.half = false;
    return true;
}

std::uint64_t popcount(const std::vector<std::uint8_t>& mask) {
    std::uint64_t n = 0;
    for (std::uint8_t b : mask) n += std::uint64_t(__builtin_popcount(b));
    return n;
}

struct TreeCheck {
    Reader& r;
    GridType type;
    std::uint32_t flags;
    std::string where;

    // io::readCompressedValues for `values` slots with the value mask `mask`.
    void compressed_values(std::uint64_t values, const std::vector<std::uint8_t>& mask, const std::string& what) {
        const std::int8_t meta = r.value<std::int8_t>(what + "'s node metadata");
        if (meta < 0 || meta > 6) r.fail(what, "has node metadata " + std::to_string(int(meta)) + ", not 0 to 6");
        if (meta == 2 || meta == 4 || meta == 5) r.skip(type.value_size, what + "'s inactive value");
        if (meta == 5) r.skip(type.value_size, what + "'s second inactive value");
        if (meta >= 3 && meta <= 5) r.skip(values / 8, what + "'s selection mask");
        const std::uint64_t count = (flags & kActiveMask) && meta != 6 ? popcount(mask) : values;
        const std::uint64_t element = type.half ? type.value_size / 2 : type.value_size;
        if (type.half && count == 0) return;
        const std::uint64_t bytes = count * element;
        if (flags & (kBlosc | kZip)) {
            const std::int64_t n = r.value<std::int64_t>(what + "'s compressed size");
            if (n <= 0) {
                if (n == INT64_MIN || std::uint64_t(-n) != bytes)
                    r.fail(what, "holds " + std::to_string(n) + " raw bytes, not the " + std::to_string(bytes) + " of its values");
                r.skip(bytes, what + "'s values");
            } else if (flags & kBlosc) {
                r.need(std::uint64_t(n), what + "'s compressed values");
                check_blosc_header(r, std::uint64_t(n), bytes, false, what + "'s compressed values");
            } else {
                r.skip(std::uint64_t(n), what + "'s compressed values");
            }
        } else {
            r.skip(bytes, what + "'s values");
        }
    }

    std::vector<std::uint8_t> mask(std::uint64_t values, const std::string& what) {
        std::vector<std::uint8_t> m(values / 8);
        r.read(m.data(), m.size(), what);
        return m;
    }

    // An internal node of 2^(3 log2) slots, children of log2 `child_log2` (3: leaves), and the leaves'
    // value masks in the order their buffers follow.
    void internal(int log2, std::vector<std::vector<std::uint8_t>>& leaves, const std::string& what) {
        const std::uint64_t slots = std::uint64_t(1) << (3 * log2);
        const std::vector<std::uint8_t> children = mask(slots, what + "'s child mask");
        const std::vector<std::uint8_t> values = mask(slots, what + "'s value mask");
        compressed_values(slots, values, what);
        for (std::uint64_t i = 0; i < slots; ++i) {
            if (!(children[i / 8] >> (i % 8) & 1)) continue;
            // A child allocates a whole node before it is read: each must be backed by the bytes it needs.
            if (log2 == 5) {
                r.need(2 * 512 + 1, what + "'s child");
                internal(4, leaves, what);
            } else {
                leaves.push_back(mask(512, what + "'s leaf value mask"));
            }
        }
    }

    std::uint64_t leaves = 0;  // walked

    void tree() {
        const std::int32_t buffers = r.value<std::int32_t>(where + "'s buffer count");
        if (buffers != 1) r.fail(where, "has " + std::to_string(buffers) + " buffers per node, not 1");
        r.skip(type.value_size, where + "'s background");
        const std::uint32_t tiles = r.value<std::uint32_t>(where + "'s root tile count");
        const std::uint32_t children = r.value<std::uint32_t>(where + "'s root child count");
        if (tiles > r.left() / (13 + type.value_size))
            r.fail(where, "counts " + std::to_string(tiles) + " root tiles, more than the file holds");
        for (std::uint32_t t = 0; t < tiles; ++t) {
            r.skip(12 + type.value_size, where + "'s root tile");
            // Read into a bool: any byte but 0 and 1 is undefined behaviour there.
            const std::uint8_t active = r.value<std::uint8_t>(where + "'s root tile state");
            if (active > 1) r.fail(where, "has a root tile whose state is " + std::to_string(active) + ", not 0 or 1");
        }
        if (children > r.left() / (12 + 2 * 4096 + 1))
            r.fail(where, "counts " + std::to_string(children) + " root children, more than the file holds");
        // Buffers are read in the root's table order (by origin), so each child's leaves are kept by origin.
        std::map<std::tuple<std::int32_t, std::int32_t, std::int32_t>, std::vector<std::vector<std::uint8_t>>> by_origin;
        for (std::uint32_t c = 0; c < children; ++c) {
            const std::int32_t x = r.value<std::int32_t>(where + "'s child origin"), y = r.value<std::int32_t>(where + "'s child origin"),
                               z = r.value<std::int32_t>(where + "'s child origin");
            auto [it, fresh] = by_origin.try_emplace({x, y, z});
            if (!fresh)
                r.fail(where, "has two root children at (" + std::to_string(x) + ", " + std::to_string(y) + ", " +
                                  std::to_string(z) + ")");
            internal(5, it->second, where + "'s node at (" + std::to_string(x) + ", " + std::to_string(y) + ", " +
                                        std::to_string(z) + ")");
        }
        for (const auto& [origin, node_leaves] : by_origin)
            for (const std::vector<std::uint8_t>& value_mask : node_leaves) {
                ++leaves;
                // OpenVDB counts the values by this copy of the mask or by the topology's, as the
                // stream is seekable or not: a valid file holds the same mask twice.
                if (mask(512, where + "'s leaf mask") != value_mask)
                    r.fail(where, "has a leaf whose buffer's value mask is not its topology's");
                compressed_values(512, value_mask, where + "'s leaf");
            }
    }
};

void check_grid(Reader& r, const std::string& name, const GridType& type, bool instance, std::uint64_t end) {
    const std::string where = "grid '" + name + "'";
    const std::uint32_t flags = r.value<std::uint32_t>(where + "'s compression");
    const GridMetadata meta = check_metadata(r, where + "'s metadata");
    check_map(r, where + "'s transform", 0);
    if (!instance) {
        GridType read = type;
        read.half = meta.half && type.real;  // what the metadata says, not the descriptor's name
        TreeCheck tree{r, read, flags, where};
        tree.tree();
        // Delayed loading reads leaf i's node metadata from that table: it must hold every leaf.
        if (meta.delayed >= 0 && std::uint64_t(meta.delayed) < tree.leaves)
            r.fail(where, "has a delayed-load table of " + std::to_string(meta.delayed) + " leaves for a tree of " +
                              std::to_string(tree.leaves));
    }
    if (r.at() > end) r.fail(where, "runs past its end at byte " + std::to_string(end));
}

}  // namespace

void check_vdb_file(const std::string& path) {
    Reader r(path);
    if (!r.opened()) return;  // OpenVDB's open says why, as it did
    // Not a VDB file at all: OpenVDB refuses it from its magic number alone, and says so.
    if (r.size() < 8 || r.value<std::int64_t>("the magic number") != 0x56444220) return;
    const std::uint32_t version = r.value<std::uint32_t>("the file version");
    if (version < kOldestVersion || version > kNewestVersion)
        r.fail("the file version", std::to_string(version) + " is not one this reader checks (" +
                                       std::to_string(kOldestVersion) + " to " + std::to_string(kNewestVersion) +
                                       ", OpenVDB 7 to 10)");
    r.skip(8, "the library version");
    // Files have grid offsets; a stream written to a file (io::Stream) has none, and each grid
    // follows its descriptor.
    const bool offsets = r.value<std::uint8_t>("the grid offsets flag") != 0;
    char uuid[36];
    r.read(uuid, sizeof uuid, "the UUID");
    for (int i = 0; i < 36; ++i) {
        const bool hyphen = i == 8 || i == 13 || i == 18 || i == 23;
        const char c = uuid[i];
        const bool hex = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
        if (hyphen ? c != '-' : !hex) r.fail("the UUID", "is not 36 characters of the form 8-4-4-4-12");
    }
    (void)check_metadata(r, "the file's metadata");  // the file's own: nothing in it decides a read
    const std::int32_t grids = r.value<std::int32_t>("the grid count");
    if (grids > 0 && std::uint64_t(grids) > r.left() / 36)
        r.fail("the grid count", std::to_string(grids) + " is more than the file holds");
    std::set<std::string> names;
    for (std::int32_t g = 0; g < grids; ++g) {
        const std::string what = "grid descriptor " + std::to_string(g);
        const std::string name = r.string(what + "'s name");
        const std::string type_name = r.string(what + "'s type", 256);
        const std::string parent = r.string(what + "'s instance parent");
        GridType type;
        if (!parse_grid_type(type_name, type))
            r.fail("grid '" + name + "'", "has the type '" + type_name + "', which this reader does not check");
        std::int64_t grid_at = r.value<std::int64_t>(what + "'s grid position");
        r.skip(8, what + "'s block position");
        std::int64_t end = r.value<std::int64_t>(what + "'s end position");
        if (!offsets) {
            grid_at = std::int64_t(r.at());
            end = std::int64_t(r.size());
        }
        if (grid_at < std::int64_t(r.at()) || end < grid_at || std::uint64_t(end) > r.size())
            r.fail("grid '" + name + "'", "lies at bytes " + std::to_string(grid_at) + " to " + std::to_string(end) +
                                             ", outside the file's " + std::to_string(r.size()));
        if (!parent.empty() && !names.count(parent))
            r.fail("grid '" + name + "'", "is an instance of '" + parent + "', which no grid before it is");
        names.insert(name);
        r.seek(std::uint64_t(grid_at), what);
        check_grid(r, name, type, !parent.empty(), std::uint64_t(end));
        if (offsets) r.seek(std::uint64_t(end), what);
    }
}

}  // namespace loopfield::io::detail
