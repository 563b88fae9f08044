// loopfield C ABI — input sequences: files, caller memory, callbacks, fields.
#include <filesystem>
#include <string>

#include "errors.hpp"
#include "handles.hpp"
#include "loopfield/error.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/io/input.hpp"
#include "loopfield/io/npy.hpp"
#include "bake_options.hpp"
#include "loopfield/frame_sources.hpp"

using namespace loopfield;
using namespace loopfield::capi;

namespace {

lf_sequence new_sequence(std::unique_ptr<FrameSource> source, std::string name = {}) {
    auto handle = std::make_unique<lf_sequence_t>();
    handle->source = std::move(source);
    handle->name = std::move(name);
    return handle.release();
}

lf_sequence_t& deref(lf_sequence sequence) {
    require(sequence, "sequence");
    return *sequence;
}

// A path that should exist (not a pattern) but does not is an I/O failure, not bad input.
void require_exists(const std::string& path) {
    std::error_code ec;
    if (!io::is_frame_pattern(path) && !std::filesystem::exists(path, ec))
        throw Failure(LF_ERROR_IO, path + ": no such file or directory");
}

// Through the one input layer: frames are read when asked for.
std::unique_ptr<FrameSource> open_input(const std::string& path, const lf_input_options& o) {
    require_exists(path);
    io::InputOptions read;
    read.format = o.format ? o.format : "";
    read.placement.origin = {o.origin[0], o.origin[1], o.origin[2]};
    read.placement.voxel_size = o.voxel_size;
    read.fps = o.fps;
    read.exr_tiles_x = o.exr_tiles_x;
    read.exr_slices = o.exr_slices;
    return io::open_input(path, read).source;
}

}  // namespace

extern "C" {

LF_API lf_result LF_CALL lf_input_options_default(lf_input_options* options) {
    LF_ENTRY_BEGIN
    write_defaults(options, default_input_options());
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_sequence_open(uint32_t header_version, const char* path, const lf_input_options* options,
                                          lf_sequence* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    check_header_version(header_version);
    require(path, "path");
    const lf_input_options o = read_struct(options, default_input_options(), "lf_input_options");
    *out = new_sequence(open_input(path, o), path);
    LF_ENTRY_END(LF_ERROR_INVALID_INPUT)
}

LF_API lf_result LF_CALL lf_sequence_from_memory(uint32_t header_version, const lf_grid* grid, double fps,
                                                 const float* data, uint64_t float_count, int32_t frame_count,
                                                 int32_t buffer_mode, lf_sequence* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    check_header_version(header_version);
    require(data, "data");
    const BufferMode mode = to_buffer_mode(buffer_mode);
    // Grid, fps, frame count and float_count are checked by the source (float_count: BufferTooSmall).
    auto borrowed =
        std::make_unique<BorrowedSource>(to_grid(grid), fps, data, std::size_t(float_count), frame_count);
    if (mode == BufferMode::borrow) {
        *out = new_sequence(std::move(borrowed));
    } else {
        Sequence copy;
        copy.grid = borrowed->grid();
        copy.fps = fps;
        copy.frames.reserve(std::size_t(frame_count));
        for (int i = 0; i < frame_count; ++i) copy.frames.push_back(*borrowed->load(i));
        try {
            copy.validate();
        } catch (const Error& e) {
            throw Failure(LF_ERROR_INVALID_INPUT, e.what());
        }
        *out = new_sequence(std::make_unique<SequenceSource>(std::move(copy)));
    }
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_sequence_from_callback(uint32_t header_version, const lf_grid* grid, double fps,
                                                   int32_t frame_count, lf_load_frame_fn load, void* user_data,
                                                   lf_sequence* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    check_header_version(header_version);
    require(reinterpret_cast<const void*>(load), "load");
    const Grid g = to_grid(grid);
    auto loader = [load, user_data](int index, Frame& frame) {
        const std::uint64_t floats = std::uint64_t(frame.size()) * 3;
        const std::int32_t status = load(user_data, index, &frame.data()->x, floats);
        if (status != 0)
            throw Failure(LF_ERROR_CALLBACK, "the frame callback returned " + std::to_string(status) + " for frame " +
                                                 std::to_string(index));
    };
    *out = new_sequence(std::make_unique<CallbackSource>(g, fps, frame_count, loader));
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_sequence_from_field(lf_field field, lf_sequence* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    require(field, "field");
    *out = new_sequence(std::make_unique<FieldFrameSource>(field->field));
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_sequence_get_grid(lf_sequence sequence, lf_grid* out) {
    LF_ENTRY_BEGIN
    lf_sequence_t& s = deref(sequence);
    require(out, "out");
    *out = from_grid(s.source->grid());
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_sequence_get_fps(lf_sequence sequence, double* out) {
    LF_ENTRY_BEGIN
    lf_sequence_t& s = deref(sequence);
    require(out, "out");
    *out = s.source->fps();
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_sequence_get_frame_count(lf_sequence sequence, int32_t* out) {
    LF_ENTRY_BEGIN
    lf_sequence_t& s = deref(sequence);
    require(out, "out");
    *out = s.source->frame_count();
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_sequence_read_frame(lf_sequence sequence, int32_t index, float* out, uint64_t float_count) {
    LF_ENTRY_BEGIN
    lf_sequence_t& s = deref(sequence);
    require(out, "out");
    const std::uint64_t needed = std::uint64_t(s.source->grid().voxel_count()) * 3;
    if (float_count < needed)
        throw Failure(LF_ERROR_BUFFER_TOO_SMALL,
                      "float_count is " + std::to_string(float_count) + ", a frame needs " + std::to_string(needed));
    if (index < 0 || index >= s.source->frame_count())
        throw Failure(LF_ERROR_OUT_OF_RANGE, "frame " + std::to_string(index) + " is outside [0, " +
                                                 std::to_string(s.source->frame_count()) + ")");
    std::lock_guard<std::mutex> lock(s.mutex);
    const std::shared_ptr<const Frame> frame = s.source->load(index);
    std::copy(&frame->data()->x, &frame->data()->x + needed, out);
    LF_ENTRY_END(LF_ERROR_INVALID_INPUT)
}

LF_API lf_result LF_CALL lf_sequence_save(lf_sequence sequence, const char* path) {
    LF_ENTRY_BEGIN
    lf_sequence_t& s = deref(sequence);
    require(path, "path");
    Sequence all;
    {
        std::lock_guard<std::mutex> lock(s.mutex);
        all.grid = s.source->grid();
        all.fps = s.source->fps();
        for (const auto& frame : load_frames(*s.source)) all.frames.push_back(*frame);
    }
    io::write_npy(path, all);
    LF_ENTRY_END(LF_ERROR_IO)
}

LF_API lf_result LF_CALL lf_sequence_release(lf_sequence sequence) {
    LF_ENTRY_BEGIN
    delete sequence;
    LF_ENTRY_END(LF_ERROR_INTERNAL)
}

}  // extern "C"
