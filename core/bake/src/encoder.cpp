#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "codec/unit_encode.hpp"
#include "field/field_impl.hpp"
#include "loopfield/encoder.hpp"
#include "loopfield/error.hpp"
#include "finite.hpp"
#include "parallel.hpp"

namespace loopfield {

namespace {

/// What encoding one unit produced, kept until the group's units are appended in order.
struct EncodedUnit {
    std::vector<std::uint8_t> bytes;
    detail::UnitMode mode = detail::UnitMode::coded;
    float abs_bound = 0.0f;
    double max_error = 0.0, sum_sq_error = 0.0;  // absolute, vector length
};

/// Largest float per-component bound whose vector length sqrt(3) * e stays within `vector_bound`.
float component_bound(double vector_bound) {
    float e = float(vector_bound / std::sqrt(3.0));
    while (e > 0.0f && double(e) * std::sqrt(3.0) > vector_bound) e = std::nextafter(e, 0.0f);
    return e;
}

/// Vector errors of `decoded` against `original` (both contiguous AoS of the unit's extent).
void measure(const float* original, const float* decoded, std::size_t values, double& max_error, double& sum_sq) {
    max_error = 0.0;
    sum_sq = 0.0;
    for (std::size_t i = 0; i < values; i += 3) {
        const double dx = double(decoded[i]) - original[i], dy = double(decoded[i + 1]) - original[i + 1],
                     dz = double(decoded[i + 2]) - original[i + 2];
        const double sq = dx * dx + dy * dy + dz * dz;
        sum_sq += sq;
        max_error = std::max(max_error, std::sqrt(sq));
    }
}

/// A frame group too large for memory: its frames appended to a temporary file, read back
/// a z-slab at a time (a slab of a frame is contiguous: x fastest, then y, then z). The file
/// has no name once open where the system allows it (POSIX), else it is removed when closed.
class GroupFile {
public:
    explicit GroupFile(std::size_t frame_voxels) : frame_voxels_(frame_voxels) {
        std::random_device entropy;
        path_ = std::filesystem::temp_directory_path() /
                ("loopfield-encoder-" + std::to_string(entropy()) + std::to_string(entropy()) + ".tmp");
        file_.open(path_, std::ios::in | std::ios::out | std::ios::binary | std::ios::trunc);
        if (!file_) fail("cannot create");
        std::error_code ec;
        if (std::filesystem::remove(path_, ec)) path_.clear();
    }
    ~GroupFile() {
        file_.close();
        std::error_code ec;
        if (!path_.empty()) std::filesystem::remove(path_, ec);
    }
    GroupFile(const GroupFile&) = delete;
    GroupFile& operator=(const GroupFile&) = delete;

    /// Frame `t` of the group (frames come in order, from 0 after each rewind()).
    void write(int t, const Frame& frame) {
        file_.seekp(std::streamoff(t) * std::streamoff(frame_bytes()));
        file_.write(reinterpret_cast<const char*>(frame.data()), std::streamsize(frame_bytes()));
        file_.flush();
        if (!file_) fail("cannot write a frame to");
    }
    /// Voxels [first, first + count) of frame t into out.
    void read(int t, std::size_t first, std::size_t count, glm::vec3* out) {
        file_.seekg(std::streamoff(t) * std::streamoff(frame_bytes()) + std::streamoff(first * sizeof(glm::vec3)));
        file_.read(reinterpret_cast<char*>(out), std::streamsize(count * sizeof(glm::vec3)));
        if (!file_) fail("cannot read a frame back from");
    }

private:
    std::size_t frame_bytes() const { return frame_voxels_ * sizeof(glm::vec3); }
    [[noreturn]] void fail(const char* what) {
        const int err = errno;
        throw FileError("encoder: " + std::string(what) + " the temporary file of a frame group in " +
                            std::filesystem::temp_directory_path().string() + ": " + std::strerror(err),
                        err);
    }
    std::size_t frame_voxels_;
    std::filesystem::path path_;
    std::fstream file_;
};

// The largest |v| of a frame: one sqrt per frame, since the squared speeds order as the speeds.
double max_speed(const Frame& frame) {
    double largest2 = 0.0;
    for (const glm::vec3& v : frame) largest2 = std::max(largest2, double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z);
    return std::sqrt(largest2);
}

}  // namespace

struct FieldEncoder::Impl {
    Grid grid;
    int frame_count = 0;
    double fps = 0.0;
    EncodeOptions options;
    std::string provenance;
    detail::UnitLayout layout;
    std::vector<Frame> group;            // the group's frames in memory, or:
    std::unique_ptr<GroupFile> spilled;  // in a file, when the group exceeds options.max_group_bytes
    int group_frames_added = 0;
    int added = 0;
    double running_max_speed = 0.0;
    double known_max_speed = -1.0;  // >= 0 when the whole loop's maximum is known up front
    std::vector<detail::UnitEntry> units;
    std::vector<std::uint8_t> payload;
    double max_error = 0.0, sum_sq_error = 0.0;
    bool finished = false;
    std::unique_ptr<detail::ThreadPool> pool;  // options.threads, kept for every group

    void add_to_group(const Frame& frame);
    void encode_group();
    /// Encodes bricks [first, last), reading frame t's voxel (x, y, z) at frames[t][index(x, y, z - z0)].
    void encode_bricks(std::size_t first, std::size_t last, int group_index, double vector_bound,
                       const std::vector<const glm::vec3*>& frames, int z0, std::vector<EncodedUnit>& encoded) const;
    EncodedUnit encode_unit(std::size_t brick, int group_index, double vector_bound,
                            const std::vector<const glm::vec3*>& frames, int z0) const;
};

EncodedUnit FieldEncoder::Impl::encode_unit(std::size_t brick, int group_index, double vector_bound,
                                            const std::vector<const glm::vec3*>& frames, int z0) const {
    const detail::UnitShape shape = layout.shape(brick, group_index);
    const glm::ivec3 origin = layout.brick_coords(brick) * layout.brick;
    thread_local std::vector<float> in, decoded;
    in.resize(shape.values());
    decoded.resize(shape.values());
    float* dst = in.data();
    for (int t = 0; t < shape.nt; ++t)
        for (int z = 0; z < shape.nz; ++z)
            for (int y = 0; y < shape.ny; ++y) {
                const glm::vec3* row = frames[std::size_t(t)] + grid.index(origin.x, origin.y + y, origin.z + z - z0);
                std::copy(&row[0].x, &row[0].x + 3 * std::size_t(shape.nx), dst);
                dst += 3 * std::size_t(shape.nx);
            }
    const detail::OutLayout contiguous{3 * std::size_t(shape.nx), 3 * shape.voxels() / std::size_t(shape.nz),
                                       3 * shape.voxels()};
    const bool lossy = codec_is_lossy(options.codec);
    EncodedUnit r;
    r.abs_bound = lossy ? component_bound(vector_bound) : 0.0f;
    const std::size_t exact_bytes = shape.values() * sizeof(float);
    // zfp's accuracy mode bounds the error closely but not strictly: retry tighter, then fall back.
    for (int attempt = 0; attempt < 4; ++attempt) {
        const float bound = r.abs_bound / float(1 << attempt);
        r.bytes.clear();
        r.mode = detail::encode_unit(options.codec, in.data(), shape, bound, options.zstd_level, r.bytes);
        if (r.mode == detail::UnitMode::exact || r.bytes.size() >= exact_bytes) break;
        detail::decode_unit(options.codec, r.mode, r.bytes.data(), r.bytes.size(), shape, r.abs_bound, decoded.data(),
                            contiguous, -1, "encoder verification");
        measure(in.data(), decoded.data(), shape.values(), r.max_error, r.sum_sq_error);
        if (!lossy || r.max_error <= vector_bound) return r;
        if (options.codec != Codec::zfp3d && options.codec != Codec::zfp4d) break;
    }
    r.bytes.clear();
    detail::encode_exact(in.data(), shape, r.bytes);
    r.mode = options.codec == Codec::raw ? detail::UnitMode::coded : detail::UnitMode::exact;
    r.max_error = r.sum_sq_error = 0.0;
    return r;
}

void FieldEncoder::Impl::add_to_group(const Frame& frame) {
    const std::size_t group_bytes = std::size_t(options.frames_per_group) * grid.voxel_count() * sizeof(glm::vec3);
    if (options.max_group_bytes > 0 && group_bytes > options.max_group_bytes) {
        if (!spilled) spilled = std::make_unique<GroupFile>(grid.voxel_count());
        spilled->write(group_frames_added, frame);
    } else {
        group.push_back(frame);
    }
    ++group_frames_added;
}

void FieldEncoder::Impl::encode_bricks(std::size_t first, std::size_t last, int group_index, double vector_bound,
                                       const std::vector<const glm::vec3*>& frames, int z0,
                                       std::vector<EncodedUnit>& encoded) const {
    pool->for_each(last - first, [&](std::size_t i) {
        encoded[first + i] = encode_unit(first + i, group_index, vector_bound, frames, z0);
    });
}

void FieldEncoder::Impl::encode_group() {
    const int group_index = int(units.size() / layout.brick_count());
    const double reference = known_max_speed >= 0.0 ? known_max_speed : running_max_speed;
    const double vector_bound = codec_is_lossy(options.codec) ? options.tolerance * reference : 0.0;
    std::vector<EncodedUnit> encoded(layout.brick_count());
    if (!spilled) {
        std::vector<const glm::vec3*> frames;
        for (const Frame& f : group) frames.push_back(f.data());
        encode_bricks(0, encoded.size(), group_index, vector_bound, frames, 0, encoded);
    } else {
        // One layer of bricks (brick indices are x fastest, then y, then z) at a time, from a slab
        // of `brick` voxel layers of each frame.
        const std::size_t layer_bricks = std::size_t(layout.bricks.x) * std::size_t(layout.bricks.y);
        const std::size_t plane = std::size_t(grid.dims.x) * std::size_t(grid.dims.y);
        std::vector<Frame> slabs(static_cast<std::size_t>(group_frames_added));
        std::vector<const glm::vec3*> frames(slabs.size());
        for (int bz = 0; bz < layout.bricks.z; ++bz) {
            const int z0 = bz * layout.brick, z1 = std::min(grid.dims.z, z0 + layout.brick);
            for (std::size_t t = 0; t < slabs.size(); ++t) {
                slabs[t].resize(plane * std::size_t(z1 - z0));
                spilled->read(int(t), plane * std::size_t(z0), slabs[t].size(), slabs[t].data());
                frames[t] = slabs[t].data();
            }
            encode_bricks(std::size_t(bz) * layer_bricks, std::size_t(bz + 1) * layer_bricks, group_index,
                          vector_bound, frames, z0, encoded);
        }
    }
    for (const EncodedUnit& e : encoded) {
        if (payload.size() + e.bytes.size() < payload.size()) throw Error("encoder: payload size overflows");
        detail::UnitEntry entry;
        entry.offset = payload.size();
        entry.size = std::uint32_t(e.bytes.size());
        entry.checksum = detail::checksum(e.bytes.data(), e.bytes.size());
        entry.mode = e.mode;
        entry.abs_bound = e.abs_bound;
        units.push_back(entry);
        payload.insert(payload.end(), e.bytes.begin(), e.bytes.end());
        max_error = std::max(max_error, e.max_error);
        sum_sq_error += e.sum_sq_error;
    }
    group.clear();
    group_frames_added = 0;
}

FieldEncoder::FieldEncoder(const Grid& grid, int frame_count, double fps, const EncodeOptions& options,
                           const std::string& provenance_json)
    : impl_(std::make_unique<Impl>()) {
    grid.validate();
    if (frame_count < 1 || frame_count > 1000000)
        throw Error("encoder: K (frame count) is " + std::to_string(frame_count) + ", must be in [1, 1000000]");
    if (!(std::isfinite(fps) && fps > 0.0)) throw Error("encoder: frame rate is " + std::to_string(fps) + ", must be > 0");
    options.validate();
    const nlohmann::json j = nlohmann::json::parse(provenance_json, nullptr, false);
    if (j.is_discarded() || !j.is_object())
        throw Error("encoder: provenance is not a JSON object: '" + provenance_json.substr(0, 60) + "'");
    Impl& m = *impl_;
    m.grid = grid;
    m.frame_count = frame_count;
    m.fps = fps;
    m.options = options;
    m.provenance = j.dump();
    m.layout = detail::make_layout(grid, frame_count, options.brick, options.frames_per_group);
    m.pool = std::make_unique<detail::ThreadPool>(options.threads);
}

FieldEncoder::~FieldEncoder() = default;

void FieldEncoder::add_frame(const Frame& frame) {
    Impl& m = *impl_;
    if (m.finished) throw Error("encoder: add_frame after finish");
    if (m.added >= m.frame_count)
        throw Error("encoder: frame " + std::to_string(m.added) + " is one more than K = " + std::to_string(m.frame_count));
    if (m.known_max_speed < 0.0) {  // else encode_field checked every frame and took the top speed first
        detail::validate_frame(*m.pool, m.grid, frame, "encoder: frame " + std::to_string(m.added));
        m.running_max_speed = std::max(m.running_max_speed, max_speed(frame));
    }
    m.add_to_group(frame);
    ++m.added;
    const int group_index = int(m.units.size() / m.layout.brick_count());
    const int group_frames = std::min(m.options.frames_per_group, m.frame_count - group_index * m.options.frames_per_group);
    if (m.group_frames_added == group_frames) m.encode_group();
}

void FieldEncoder::add_frame(const glm::vec3* voxels, std::size_t voxel_count) {
    if (voxels == nullptr && voxel_count > 0) throw Error("encoder: null frame data");
    add_frame(Frame(voxels, voxels + voxel_count));
}

int FieldEncoder::frames_added() const { return impl_->added; }

std::shared_ptr<const Field> FieldEncoder::finish() {
    Impl& m = *impl_;
    if (m.finished) throw Error("encoder: finish called twice");
    if (m.added != m.frame_count)
        throw Error("encoder: " + std::to_string(m.added) + " frames added, K = " + std::to_string(m.frame_count));
    m.finished = true;
    const double max_speed = m.known_max_speed >= 0.0 ? std::max(m.known_max_speed, m.running_max_speed) : m.running_max_speed;
    const double values = double(m.frame_count) * double(m.grid.voxel_count());
    detail::AssetHeader h;
    h.grid = m.grid;
    h.frame_count = m.frame_count;
    h.fps = m.fps;
    h.codec = m.options.codec;
    h.brick = m.options.brick;
    h.frames_per_group = m.options.frames_per_group;
    h.tolerance = codec_is_lossy(m.options.codec) ? m.options.tolerance : 0.0;
    h.max_speed = max_speed;
    h.max_rel_error = max_speed > 0.0 ? m.max_error / max_speed : 0.0;
    h.rms_rel_error = max_speed > 0.0 ? std::sqrt(m.sum_sq_error / values) / max_speed : 0.0;
    auto impl = std::make_unique<Field::Impl>();
    impl->source = "encoded field";
    impl->owned = detail::build_asset(h, m.units, m.provenance, m.payload);
    m.payload = {};
    m.units = {};
    impl->data = impl->owned.data();
    impl->size = impl->owned.size();
    impl->attach(false);
    return std::shared_ptr<const Field>(new Field(std::move(impl)));
}

std::shared_ptr<const Field> encode_field(const Grid& grid, double fps, const std::vector<Frame>& frames,
                                          const EncodeOptions& options, const std::string& provenance_json) {
    grid.validate();
    if (frames.empty()) throw Error("encode_field: no frames (K must be >= 1)");
    FieldEncoder encoder(grid, int(frames.size()), fps, options, provenance_json);
    double top_speed = 0.0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        detail::validate_frame(*encoder.impl_->pool, grid, frames[k], "encode_field: frame " + std::to_string(k));
        top_speed = std::max(top_speed, max_speed(frames[k]));
    }
    encoder.impl_->known_max_speed = top_speed;
    for (const Frame& f : frames) encoder.add_frame(f);
    return encoder.finish();
}

}  // namespace loopfield
