#include <cstring>
#include <ostream>

#include "../codec/half.hpp"
#include "field_impl.hpp"
#include "loopfield/asset.hpp"
#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"
#include "../parallel.hpp"
#include "../platform/file_mapping.hpp"

namespace loopfield {

Field::Impl::~Impl() {
    platform::MappedFile::unmap(mapping, mapping_size);
}

void Field::Impl::attach(bool check_units) {
    header = detail::parse_asset(data, size, check_units, source);
    layout = detail::make_layout(header.grid, header.frame_count, header.brick, header.frames_per_group);
    table = data + header.sections[detail::section_units].offset;
    payload = data + header.sections[detail::section_payload].offset;
    const detail::SectionEntry& p = header.sections[detail::section_provenance];
    provenance.assign(reinterpret_cast<const char*>(data + p.offset), std::size_t(p.size));
    while (!provenance.empty() && provenance.back() == '\0') provenance.pop_back();
    checked = std::make_unique<std::atomic<bool>[]>(layout.unit_count());
}

void Field::Impl::decode(std::size_t u, float* out, const detail::OutLayout& out_layout, int only_frame,
                         detail::KeptDetails* kept) const {
    const detail::UnitEntry e = unit(u);
    const std::uint8_t* bytes = payload + e.offset;
    const std::size_t brick = u % layout.brick_count();
    const int group = int(u / layout.brick_count());
    if (!checked[u].load(std::memory_order_relaxed)) {
        if (detail::checksum(bytes, e.size) != e.checksum)
            throw Error(source + ": payload: unit " + std::to_string(u) + " (brick " + std::to_string(brick) +
                        ", group " + std::to_string(group) + "): checksum mismatch (corrupt data)");
        checked[u].store(true, std::memory_order_relaxed);
    }
    thread_local std::string what;  // names the unit in errors; reused, so a decode allocates nothing
    what.assign(source).append(": unit ").append(std::to_string(u));
    if (kept && kept->unit != u) {
        kept->unit = u;
        kept->let_go();
    }
    detail::decode_unit(header.codec, e.mode, bytes, e.size, layout.shape(brick, group), e.abs_bound, out, out_layout,
                        only_frame, what.c_str(), kept);
}

Field::Field(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Field::~Field() = default;

std::shared_ptr<const Field> Field::open(const std::string& path, FileAccess access) {
    auto impl = std::make_unique<Impl>();
    impl->source = path;
    platform::MappedFile file = platform::MappedFile::open(
        path, access == FileAccess::read ? platform::LoadMode::read : platform::LoadMode::map);
    impl->data = file.data();  // stays valid after release(), also for an empty file
    impl->size = file.size();
    const platform::MappedFile::Released mapping = file.release();
    impl->mapping = mapping.base;
    impl->mapping_size = mapping.size;
    impl->attach(false);
    return std::shared_ptr<const Field>(new Field(std::move(impl)));
}

std::shared_ptr<const Field> Field::from_memory(const void* data, std::size_t size, BufferMode mode) {
    if (data == nullptr && size > 0) throw Error("buffer: null data with size " + std::to_string(size));
    auto impl = std::make_unique<Impl>();
    impl->source = "buffer";
    if (mode == BufferMode::copy) {
        // Validate in place first, so a corrupt buffer never causes a large copy.
        detail::parse_asset(static_cast<const std::uint8_t*>(data), size, false, impl->source);
        const auto* b = static_cast<const std::uint8_t*>(data);
        impl->owned.assign(b, b + size);
        impl->data = impl->owned.data();
    } else {
        impl->data = static_cast<const std::uint8_t*>(data);
    }
    impl->size = size;
    impl->attach(false);
    return std::shared_ptr<const Field>(new Field(std::move(impl)));
}

const Grid& Field::grid() const { return impl_->header.grid; }
int Field::frame_count() const { return impl_->header.frame_count; }
double Field::fps() const { return impl_->header.fps; }
Codec Field::codec() const { return impl_->header.codec; }
double Field::tolerance() const { return impl_->header.tolerance; }
double Field::max_speed() const { return impl_->header.max_speed; }
double Field::max_rel_error() const { return impl_->header.max_rel_error; }
double Field::rms_rel_error() const { return impl_->header.rms_rel_error; }
int Field::brick() const { return impl_->header.brick; }
int Field::frames_per_group() const { return impl_->header.frames_per_group; }
asset::FormatVersion Field::format_version() const { return {impl_->header.major, impl_->header.minor}; }
glm::ivec3 Field::brick_counts() const { return impl_->layout.bricks; }
int Field::group_count() const { return impl_->layout.groups; }
std::size_t Field::unit_count() const { return impl_->layout.unit_count(); }
int Field::frames_in_group(int group) const {
    if (group < 0 || group >= group_count())
        throw Error("field: group " + std::to_string(group) + " out of range [0, " + std::to_string(group_count()) + ")");
    return std::min(frames_per_group(), frame_count() - group * frames_per_group());
}
const std::string& Field::provenance_json() const { return impl_->provenance; }
std::size_t Field::byte_size() const { return impl_->size; }
std::size_t Field::dense_bytes() const { return std::size_t(frame_count()) * grid().voxel_count() * 3 * sizeof(float); }
const std::uint8_t* Field::data() const { return impl_->data; }

Field::UnitCounts Field::unit_counts() const {
    UnitCounts c;
    for (std::size_t u = 0; u < unit_count(); ++u) switch (impl_->unit(u).mode) {
            case detail::UnitMode::constant: ++c.constant; break;
            case detail::UnitMode::exact: ++c.exact; break;
            case detail::UnitMode::coded: ++(codec() == Codec::raw ? c.exact : c.coded); break;
            case detail::UnitMode::coded_frames:
            case detail::UnitMode::coded_frames_xyz:
            case detail::UnitMode::detail_frames_xyz: ++c.coded; break;
        }
    return c;
}

namespace {
void check_decode_frame(const Field& f, int k, const void* out) {
    if (k < 0 || k >= f.frame_count())
        throw Error("decode_frame: frame " + std::to_string(k) + " out of range [0, " + std::to_string(f.frame_count()) + ")");
    if (out == nullptr) throw Error("decode_frame: null output buffer");
}
void check_threads(int threads, const char* what) {
    if (threads < 0) throw Error(std::string(what) + ": threads is " + std::to_string(threads) + ", must be >= 0");
}
}  // namespace

void Field::decode_frame(int k, float* out, int threads) const {
    check_decode_frame(*this, k, out);
    check_threads(threads, "decode_frame");
    const int workers = detail::resolve_threads(threads);
    impl_->decode_frame(k, out, workers == 1 ? nullptr : impl_->decode_threads(workers).get(), nullptr);
}

void Field::Impl::decode_frame(int k, float* out, detail::ThreadPool* pool, detail::KeptDetails* kept) const {
    const int group = k / header.frames_per_group, j = k % header.frames_per_group;
    const Grid& grid = header.grid;
    const glm::ivec3 dims = grid.dims;
    const int b = header.brick;
    // Frame stride 0: the one decoded frame lands at the brick's place in `out`.
    const detail::OutLayout frame_layout{3 * std::size_t(dims.x), 3 * std::size_t(dims.x) * std::size_t(dims.y), 0};
    const detail::OutLayout unit_layout{3 * std::size_t(b), 3 * std::size_t(b) * b, 3 * std::size_t(b) * b * b};
    const std::size_t bricks = layout.brick_count();
    // On one thread `out` is this call's alone, so a unit may rebuild its frame right there
    // rather than in a scratch brick copied over (a copy that took 15 % of a pred decode_frame);
    // not the last brick, whose rows end where `out` does, leaving no floats to read ahead.
    detail::OutLayout in_place_layout = frame_layout;
    in_place_layout.in_place = pool == nullptr;
    const auto decode_brick = [&](std::size_t brick) {
        const std::size_t u = std::size_t(group) * bricks + brick;
        const glm::ivec3 origin = layout.brick_coords(brick) * b;
        float* base = out + 3 * grid.index(origin.x, origin.y, origin.z);
        const bool whole_unit = unit(u).mode == detail::UnitMode::coded && header.codec == Codec::zfp4d;
        if (!whole_unit) {
            decode(u, base, brick + 1 < bricks ? in_place_layout : frame_layout, j, kept ? &kept[brick] : nullptr);
            return;
        }
        // zfp-4D decodes every frame of the unit at once: go through a unit buffer.
        thread_local std::vector<float> unit_values;
        unit_values.resize(std::size_t(b) * b * b * 3 * std::size_t(header.frames_per_group));
        decode(u, unit_values.data(), unit_layout, -1);
        const detail::UnitShape s = layout.shape(brick, group);
        for (int z = 0; z < s.nz; ++z)
            for (int y = 0; y < s.ny; ++y)
                std::memcpy(base + std::size_t(z) * frame_layout.slice + std::size_t(y) * frame_layout.row,
                            unit_values.data() + std::size_t(j) * unit_layout.frame + std::size_t(z) * unit_layout.slice +
                                std::size_t(y) * unit_layout.row,
                            std::size_t(s.nx) * 3 * sizeof(float));
    };
    if (pool == nullptr) {
        for (std::size_t brick = 0; brick < bricks; ++brick) decode_brick(brick);
    } else {
        pool->for_each(bricks, decode_brick);
    }
}

std::shared_ptr<detail::ThreadPool> Field::Impl::decode_threads(int threads) const {
    std::lock_guard<std::mutex> lock(decode_pool_mutex);
    if (!decode_pool || decode_pool->threads() != threads) decode_pool = std::make_shared<detail::ThreadPool>(threads);
    return decode_pool;
}

namespace {
// A frame decoded by `decode` into floats, stored as float16 bits in `out`.
template <class Decode>
void decode_as_half(const Field& field, std::uint16_t* out, const Decode& decode) {
    if (out == nullptr) throw Error("decode_frame_half: null output buffer");
    thread_local std::vector<float> frame;
    frame.resize(field.grid().voxel_count() * 3);
    decode(frame.data());
    for (std::size_t i = 0; i < frame.size(); ++i) out[i] = detail::float_to_half(frame[i]);
}
}  // namespace

void Field::decode_frame_half(int k, std::uint16_t* out, int threads) const {
    decode_as_half(*this, out, [&](float* frame) { decode_frame(k, frame, threads); });
}

FramePlayer::FramePlayer(std::shared_ptr<const Field> field, int threads) : field_(std::move(field)) {
    if (!field_) throw Error("frame player: no field");
    check_threads(threads, "frame player");
    const int workers = detail::resolve_threads(threads);
    if (workers > 1) pool_ = std::make_unique<detail::ThreadPool>(workers);
    kept_.resize(field_->impl().layout.brick_count());
}

FramePlayer::~FramePlayer() = default;

void FramePlayer::decode_frame(int k, float* out) {
    check_decode_frame(*field_, k, out);
    field_->impl().decode_frame(k, out, pool_.get(), kept_.data());
}

void FramePlayer::decode_frame_half(int k, std::uint16_t* out) {
    decode_as_half(*field_, out, [&](float* frame) { decode_frame(k, frame); });
}

std::size_t FramePlayer::kept_bytes() const {
    std::size_t bytes = 0;
    for (const detail::KeptDetails& k : kept_) bytes += k.bytes();
    return bytes;
}

int FramePlayer::threads() const { return pool_ ? pool_->threads() : 1; }

FieldFrameSource::FieldFrameSource(std::shared_ptr<const Field> field, int threads)
    : field_(field ? std::move(field) : throw Error("field frames: no field")), player_(field_, threads) {}

std::shared_ptr<const Frame> FieldFrameSource::load(int index) {
    if (index < 0 || index >= field_->frame_count())
        throw Error("frame " + std::to_string(index) + " out of range [0, " + std::to_string(field_->frame_count()) + ")");
    auto frame = std::make_shared<Frame>(field_->grid().voxel_count());
    player_.decode_frame(index, &frame->data()->x);
    return frame;
}

std::vector<Frame> Field::decode_all(int threads) const {
    std::vector<Frame> frames(std::size_t(frame_count()), Frame(grid().voxel_count()));
    for (int k = 0; k < frame_count(); ++k) decode_frame(k, &frames[std::size_t(k)][0].x, threads);
    return frames;
}

void Field::decode_unit(std::size_t brick_index, int group, float* out) const {
    const Impl& m = *impl_;
    if (brick_index >= m.layout.brick_count())
        throw Error("decode_unit: brick " + std::to_string(brick_index) + " out of range [0, " +
                    std::to_string(m.layout.brick_count()) + ")");
    const int nt = frames_in_group(group);
    if (out == nullptr) throw Error("decode_unit: null output buffer");
    const std::size_t b = std::size_t(brick());
    const detail::UnitShape s = m.layout.shape(brick_index, group);
    if (std::size_t(s.nx) < b || std::size_t(s.ny) < b || std::size_t(s.nz) < b)
        std::fill(out, out + b * b * b * 3 * std::size_t(nt), 0.0f);
    m.decode(std::size_t(group) * m.layout.brick_count() + brick_index, out, {3 * b, 3 * b * b, 3 * b * b * b}, -1);
}

void Field::verify() const {
    asset::validate(impl_->data, impl_->size, true, impl_->source.c_str());
    const std::size_t b = std::size_t(brick());
    std::vector<float> unit(b * b * b * 3 * std::size_t(frames_per_group()));
    for (int g = 0; g < group_count(); ++g)
        for (std::size_t brick_index = 0; brick_index < impl_->layout.brick_count(); ++brick_index)
            decode_unit(brick_index, g, unit.data());
}

void Field::save(const std::string& path) const {
    write_file_atomically(path, [this](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(impl_->data), std::streamsize(impl_->size));
    });
}

}  // namespace loopfield
