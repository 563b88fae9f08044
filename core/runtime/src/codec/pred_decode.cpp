// `pred`'s unit decoders: a unit's frame streams (formats 1.1 to 1.3) or its single stream
// (format 1.0) read and checked, decompressed as far as the requested frames need, and handed
// frame by frame in coding order to the unit rebuilder.
#include <algorithm>
#include <string>
#include <utility>

#include "bytes.hpp"
#include "loopfield/error.hpp"
#include "pred_common.hpp"
#include "pred_side_values.hpp"
#include "pred_unit_rebuilder.hpp"
#include "pred_zstd.hpp"
#include "unit_codec.hpp"

namespace loopfield::detail {

using namespace pred;

namespace {

thread_local DecodeScratch decode_scratch;

/// Refuses flags (read from the unit, so untrusted) that predict in time a frame with no frame
/// to be predicted from: the group's first frame (its low neighbour is -1). Every other frame
/// has a low neighbour, coded before it; a nonzero flag means "predicted in time".
void check_time_flags(const TimeOrder& to, const std::uint8_t* flags, const ByteReader& errors) {
    for (int k = 0; k < to.count; ++k) {
        const int t = to.order[k];
        if (flags[t] && to.lo[t] < 0) errors.fail("pred unit predicts its first frame in time");
    }
}

/// The frames a decode needs, from the flags (which check_time_flags has accepted): every frame,
/// or `only_frame` and, transitively, the frames it is predicted from, except through frames
/// whose details are `kept` (null: none). `last` is the last one in coding order.
struct NeededFrames {
    bool needed[64];
    int last;
    NeededFrames(const TimeOrder& to, const std::uint8_t* flags, int only_frame, const bool* kept) {
        std::fill(needed, needed + 64, only_frame < 0);
        last = to.count - 1;
        if (only_frame < 0) return;
        needed[only_frame] = true;
        for (int k = to.count - 1; k >= 0; --k) {
            const int t = to.order[k];
            if (t == only_frame) last = k;
            if (!needed[t] || !flags[t] || (kept[t] && t != only_frame)) continue;
            if (to.lo[t] >= 0) needed[to.lo[t]] = true;  // never -1 after check_time_flags; kept in range regardless
            if (to.hi[t] >= 0) needed[to.hi[t]] = true;
        }
    }
};

/// The frames whose details frames after `only_frame` are predicted from: those worth keeping.
void frames_predicted_from(const TimeOrder& to, const std::uint8_t* flags, int only_frame, bool* wanted) {
    std::fill(wanted, wanted + 64, false);
    for (int t = only_frame + 1; t < to.count; ++t) {
        if (!flags[t]) continue;
        wanted[to.lo[t]] = true;
        if (to.hi[t] >= 0) wanted[to.hi[t]] = true;
    }
}

}  // namespace

void pred_decode(UnitMode mode, const std::uint8_t* payload, std::size_t size, const UnitShape& shape,
                 float abs_bound, float* out, const OutLayout& layout, int only_frame, const char* what,
                 KeptDetails* kept) {
    ZstdDecoder& zstd = thread_zstd();
    ByteReader r(payload, size, what);
    const std::size_t n = 3 * shape.voxels();
    const std::uint8_t* flags = r.take(std::size_t(shape.nt));
    const TimeOrder to(shape.nt);
    struct FrameEntry {
        std::size_t bytes, varint_bytes, exact_count, offset;
    } entries[64];
    std::size_t offset = 0;
    for (int k = 0; k < to.count; ++k) {
        FrameEntry& e = entries[k];
        e.bytes = std::size_t(r.varint());
        e.varint_bytes = std::size_t(r.varint());
        e.exact_count = std::size_t(r.varint());
        if (e.varint_bytes > n * 10 || e.exact_count > n) r.fail("pred frame's side streams larger than its brick");
        if (e.bytes > size) r.fail("pred frame's stream larger than its unit");
        e.offset = offset;
        offset += e.bytes;
    }
    if (offset != r.remaining()) r.fail("pred frame streams do not fill the unit");
    const std::uint8_t* streams = r.take(offset);
    check_time_flags(to, flags, r);
    // Frames kept from the decodes before: details of format 1.3 only, for one frame at a time.
    if (mode != UnitMode::detail_frames_xyz || only_frame < 0) kept = nullptr;
    bool from_kept[64] = {}, wanted[64] = {};
    if (kept) {
        kept->frames.resize(std::size_t(to.count));
        for (int t = 0; t < to.count; ++t) from_kept[t] = !kept->frames[std::size_t(t)].empty();
        frames_predicted_from(to, flags, only_frame, wanted);
    }
    const NeededFrames need(to, flags, only_frame, from_kept);
    DecodeScratch& s = decode_scratch;
    const SpaceScheme scheme = mode == UnitMode::coded_frames ? SpaceScheme::faces_zyx : SpaceScheme::faces_xyz;
    UnitRebuilder rebuild(shape, scheme, mode == UnitMode::detail_frames_xyz, to, flags, abs_bound, out, layout,
                          only_frame, s, r);
    // Kept frames are read where they are, and the frames to keep are decoded straight into their
    // own store, so nothing is copied.
    if (kept)
        for (int t = 0; t < to.count; ++t) {
            std::vector<float>& store = kept->frames[std::size_t(t)];
            if (!from_kept[t] && wanted[t] && need.needed[t]) {
                if (!kept->spare.empty()) {
                    store = std::move(kept->spare.back());
                    kept->spare.pop_back();
                }
                store.resize(n + 4);  // + 4: read four floats at a time
            }
            if (!store.empty()) rebuild.place_details(t, store.data());
        }
    try {
        for (int k = 0; k <= need.last; ++k) {
            const int t = to.order[k];
            if (!need.needed[t] || (from_kept[t] && t != only_frame)) continue;  // its stream is never read
            const FrameEntry& e = entries[k];
            if (e.bytes == 0) {  // all codes zero
                if (e.varint_bytes + e.exact_count > 0) r.fail("pred frame " + std::to_string(t) + " has side values but no codes");
                s.specials.clear();
                rebuild.frame(t, nullptr);
                continue;
            }
            const std::size_t raw_size = n + e.varint_bytes + 4 * e.exact_count;
            reserve_scratch(s.raw, raw_size + 4);  // + 4: codes are read four at a time
            const std::size_t got = ZSTD_decompressDCtx(zstd.framed_d, s.raw.data(), raw_size, streams + e.offset, e.bytes);
            if (ZSTD_isError(got) || got != raw_size) r.fail("pred frame " + std::to_string(t) + "'s stream is corrupt");
            SideStreams side{ByteReader(s.raw.data() + n, e.varint_bytes, what), s.raw.data() + n + e.varint_bytes,
                             e.exact_count};
            const auto* codes = reinterpret_cast<const std::int8_t*>(s.raw.data());
            // Without side values the encoder wrote no special code: the scan is skipped (and a forged
            // one decodes as the bin it spells).
            if (e.varint_bytes + e.exact_count > 0)
                read_specials(codes, n, side, s.specials);
            else
                s.specials.clear();
            rebuild.frame(t, codes);
            if (side.varints.remaining() != 0 || side.exact_index != e.exact_count)
                r.fail("pred frame " + std::to_string(t) + "'s side streams do not match its codes");
        }
    } catch (...) {
        if (kept) kept->let_go();  // some may be half written
        throw;
    }
    if (kept)
        for (int t = 0; t < to.count; ++t) {
            std::vector<float>& store = kept->frames[std::size_t(t)];
            if (!wanted[t] && !store.empty()) kept->spare.push_back(std::exchange(store, {}));
        }
}

void pred_decode_single_stream(const std::uint8_t* payload, std::size_t size, const UnitShape& shape,
                               float abs_bound, float* out, const OutLayout& layout, int only_frame,
                               const char* what) {
    ZstdDecoder& zstd = thread_zstd();
    ByteReader r(payload, size, what);
    const std::size_t n = 3 * shape.voxels(), values = shape.values();
    const std::uint64_t varint_bytes = r.varint(), exact_count = r.varint();
    if (varint_bytes > values * 10 || exact_count > values) r.fail("pred unit side streams larger than its brick");
    const std::size_t raw_size = std::size_t(shape.nt) + values + std::size_t(varint_bytes) + std::size_t(exact_count) * 4;
    DecodeScratch& s = decode_scratch;
    reserve_scratch(s.raw, raw_size + 4);  // + 4: codes are read four at a time
    ZstdPrefix raw(zstd.d, payload + (size - r.remaining()), r.remaining(), s.raw.data(), raw_size, r);
    raw.ensure(std::size_t(shape.nt));
    const std::uint8_t* flags = s.raw.data();
    const auto* codes = reinterpret_cast<const std::int8_t*>(flags + shape.nt);
    SideStreams side{ByteReader(flags + shape.nt + values, std::size_t(varint_bytes), what),
                     flags + shape.nt + values + varint_bytes, std::size_t(exact_count)};
    const TimeOrder to(shape.nt);
    check_time_flags(to, flags, r);
    const bool none_kept[64] = {};
    const NeededFrames need(to, flags, only_frame, none_kept);
    // One frame needs the codes up to its own (in coding order) and nothing of the side streams
    // stored after all codes, when there are none; otherwise the whole stream.
    if (only_frame >= 0 && varint_bytes == 0 && exact_count == 0)
        raw.ensure(std::size_t(shape.nt) + std::size_t(need.last + 1) * n);
    else
        raw.finish();
    UnitRebuilder rebuild(shape, SpaceScheme::plain_zyx, false, to, flags, abs_bound, out, layout, only_frame, s, r);
    for (int k = 0; k <= need.last; ++k) {
        const int t = to.order[k];
        const std::int8_t* ci = codes + std::size_t(k) * n;  // codes are in visiting order
        // Every frame's side values are read, a skipped one's too: the streams are shared.
        if (varint_bytes + exact_count > 0)
            read_specials(ci, n, side, s.specials);
        else
            s.specials.clear();
        if (need.needed[t]) rebuild.frame(t, ci);
    }
}

}  // namespace loopfield::detail
