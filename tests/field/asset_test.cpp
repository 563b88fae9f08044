// The .lfld asset: round trips for every codec, and every refusal naming its section.
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "loopfield/asset.hpp"
#include "loopfield/field.hpp"
#include "loopfield/encoder.hpp"
#include "synthetic_fields.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

using test::expect_error;
namespace fs = std::filesystem;

std::string tmp(const std::string& name) {
    fs::create_directories(LOOPFIELD_TEST_TMP);
    return std::string(LOOPFIELD_TEST_TMP) + "/" + name;
}

std::shared_ptr<const Field> small_field(Codec codec = Codec::pred) {
    const Grid g = test::small_grid(10, 7, 5);
    EncodeOptions o;
    o.codec = codec;
    o.tolerance = 0.01;
    o.brick = 4;
    o.frames_per_group = 3;
    return encode_field(g, 30.0, synthetic::turbulent(g, 7), o, R"({"input": "turbulent", "K": 7})");
}

std::vector<std::uint8_t> bytes_of(const Field& f) { return {f.data(), f.data() + f.byte_size()}; }

void expect_same(const Field& a, const Field& b) {
    EXPECT_EQ(a.grid(), b.grid());
    EXPECT_EQ(a.frame_count(), b.frame_count());
    EXPECT_EQ(a.fps(), b.fps());
    EXPECT_EQ(a.codec(), b.codec());
    EXPECT_EQ(a.max_rel_error(), b.max_rel_error());
    EXPECT_EQ(a.provenance_json(), b.provenance_json());
    const auto fa = a.decode_all(1), fb = b.decode_all(2);
    EXPECT_EQ(fa, fb);
}

TEST(Asset, RoundTripEveryCodec) {
    for (Codec c : all_codecs()) {
        SCOPED_TRACE(codec_name(c));
        const auto f = small_field(c);
        const std::string path = tmp(std::string("round_trip_") + codec_name(c) + ".lfld");
        f->save(path);
        EXPECT_EQ(fs::file_size(path), f->byte_size());
        const auto opened = Field::open(path);
        expect_same(*f, *opened);
        EXPECT_NO_THROW(opened->verify());
        const std::vector<std::uint8_t> image = bytes_of(*f);
        expect_same(*f, *Field::from_memory(image.data(), image.size(), BufferMode::copy));
        expect_same(*f, *Field::from_memory(image.data(), image.size(), BufferMode::borrow));
        EXPECT_NO_THROW(asset::validate(image.data(), image.size()));
        EXPECT_NE(opened->provenance_json().find("turbulent"), std::string::npos);
    }
}

TEST(Asset, SaveReplacesAtomicallyAndLeavesNoTemporaryFile) {
    const std::string dir = tmp("atomic");
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string path = dir + "/loop.lfld";
    { std::ofstream(path) << "old contents"; }
    small_field()->save(path);
    EXPECT_NO_THROW(Field::open(path));
    int entries = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        ++entries;
        EXPECT_EQ(e.path().filename(), "loop.lfld");
    }
    EXPECT_EQ(entries, 1);
    expect_error([&] { small_field()->save(dir + "/missing/loop.lfld"); }, {"missing/loop.lfld"});
    expect_error([&] { Field::open(dir + "/absent.lfld"); }, {"absent.lfld", "cannot open"});
}

/// Re-seals the header checksum after a deliberate edit, so the edit itself is what is refused.
void reseal_header(std::vector<std::uint8_t>& image) {
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), image.data(), 252);
    const std::uint32_t c = std::uint32_t(crc);
    std::memcpy(&image[252], &c, 4);
}

template <class T>
void poke(std::vector<std::uint8_t>& image, std::size_t offset, T value) {
    std::memcpy(&image[offset], &value, sizeof(T));
    reseal_header(image);
}

std::uint64_t section_offset(const std::vector<std::uint8_t>& image, int s) {
    std::uint64_t v;
    std::memcpy(&v, &image[136 + 24 * std::size_t(s)], 8);
    return v;
}

void expect_refused(const std::vector<std::uint8_t>& image, std::initializer_list<const char*> parts) {
    expect_error([&] { Field::from_memory(image.data(), image.size(), BufferMode::copy)->verify(); }, parts);
}

TEST(Asset, RefusesWrongMagicAndNewerVersion) {
    std::vector<std::uint8_t> image = bytes_of(*small_field());
    auto bad = image;
    bad[1] = 'X';
    expect_refused(bad, {"header", "magic"});
    bad = image;
    poke<std::uint16_t>(bad, 8, 2);
    poke<std::uint16_t>(bad, 10, 0);
    expect_refused(bad, {"header", "version 2.0", "newer"});
    bad = image;
    poke<std::uint16_t>(bad, 10, 7);  // a newer minor version of the same major is read
    EXPECT_NO_THROW(Field::from_memory(bad.data(), bad.size())->verify());
    expect_refused({}, {"header", "truncated"});
}

TEST(Asset, RefusesTruncationAtEveryOffset) {
    const std::vector<std::uint8_t> image = bytes_of(*small_field());
    for (std::size_t n = 0; n < image.size(); n += (n < 300 ? 1 : 7)) {
        const std::vector<std::uint8_t> cut(image.begin(), image.begin() + std::ptrdiff_t(n));
        expect_refused(cut, {"truncated"});
    }
    // The same through a file.
    const std::string path = tmp("truncated.lfld");
    { std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(image.data()), 1000); }
    expect_error([&] { Field::open(path); }, {"truncated.lfld", "truncated"});
}

TEST(Asset, RefusesAFlippedBitInEverySection) {
    const std::vector<std::uint8_t> image = bytes_of(*small_field());
    const std::size_t sections[4] = {0, section_offset(image, 0), section_offset(image, 1), section_offset(image, 2)};
    const char* names[4] = {"header", "unit table", "provenance", "payload"};
    for (std::size_t pos = 0; pos < image.size(); ++pos) {
        int s = 0;
        while (s < 3 && pos >= sections[s + 1]) ++s;
        std::vector<std::uint8_t> bad = image;
        bad[pos] ^= std::uint8_t(1u << (pos % 8));
        expect_refused(bad, {names[s]});
        if (HasFailure()) {
            ADD_FAILURE() << "at byte " << pos;
            return;
        }
    }
}

/// Re-seals every checksum a unit's payload edit breaks: the unit's own, the unit table's,
/// the payload section's and the header's, so that only the decoder can notice the edit.
void reseal_unit(std::vector<std::uint8_t>& image, std::size_t unit) {
    auto crc_of = [&](std::size_t offset, std::size_t size) {
        return std::uint32_t(crc32(crc32(0L, Z_NULL, 0), image.data() + offset, uInt(size)));
    };
    auto u64 = [&](std::size_t at) {
        std::uint64_t v;
        std::memcpy(&v, &image[at], 8);
        return std::size_t(v);
    };
    const std::size_t table = u64(136), table_size = u64(144), payload = u64(184), payload_size = u64(192);
    const std::size_t entry = table + 24 * unit;
    std::uint32_t size;
    std::memcpy(&size, &image[entry + 8], 4);
    const std::uint32_t unit_crc = crc_of(payload + u64(entry), size);
    std::memcpy(&image[entry + 12], &unit_crc, 4);
    const std::uint32_t table_crc = crc_of(table, table_size), payload_crc = crc_of(payload, payload_size);
    std::memcpy(&image[152], &table_crc, 4);
    std::memcpy(&image[200], &payload_crc, 4);
    reseal_header(image);
}

// A forged pred unit whose checksums all pass (the CRCs guard against accidents, not
// against a crafted file): every byte changed in turn is either refused with an Error or
// decodes to finite values — never a crash, a foreign exception, NaN or Inf.
TEST(Asset, ForgedPredUnitsAreRefusedOrDecodeFinite) {
    const std::shared_ptr<const Field> field = small_field();
    const std::vector<std::uint8_t> image = bytes_of(*field);
    std::size_t forged = 0, refused = 0;
    for (std::size_t unit = 0; unit < field->unit_count(); unit += 3) {
        const std::size_t entry = section_offset(image, 0) + 24 * unit;
        std::uint64_t offset;
        std::uint32_t size, mode;
        std::memcpy(&offset, &image[entry], 8);
        std::memcpy(&size, &image[entry + 8], 4);
        std::memcpy(&mode, &image[entry + 16], 4);
        if (mode != 5) continue;  // pred detail frame streams, as written since format 1.3
        for (std::size_t i = 0; i < size; ++i)
            for (const std::uint8_t value : {std::uint8_t(0x00), std::uint8_t(0xff), std::uint8_t(0x80)}) {
                std::vector<std::uint8_t> bad = image;
                std::uint8_t& byte = bad[section_offset(image, 2) + offset + i];
                if (byte == value) continue;
                byte = value;
                reseal_unit(bad, unit);
                ++forged;
                try {
                    const auto f = Field::from_memory(bad.data(), bad.size(), BufferMode::borrow);
                    for (const Frame& frame : f->decode_all(1))
                        for (const glm::vec3& v : frame)
                            ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))
                                << "unit " << unit << " byte " << i << " = " << int(value);
                } catch (const Error& e) {
                    ++refused;
                    EXPECT_NE(std::string(e.what()).find("unit"), std::string::npos) << e.what();
                }
            }
    }
    EXPECT_GT(forged, 1000u);
    EXPECT_GT(refused, 0u);  // edits of the sizes and of zstd's own headers
}

// A forged time-prediction flag on a group's first frame, which has no frame to be predicted
// from (its low neighbour is -1): refused with an Error naming the unit, on a one-frame decode
// (which walks the prediction path first) and a whole-unit one alike. Before the fix the
// one-frame decode wrote needed[-1] (ASan: stack-buffer-overflow in NeededFrames).
// Format 1.3 units (mode 5, frame streams): the payload starts with the nt flag bytes.
TEST(Asset, ForgedTimeFlagOnAGroupsFirstFrameIsRefused) {
    const std::shared_ptr<const Field> field = small_field();
    const std::vector<std::uint8_t> image = bytes_of(*field);
    const std::size_t groups = std::size_t(field->group_count()), bricks = field->unit_count() / groups;
    std::size_t tested = 0;
    for (std::size_t unit = 0; unit < field->unit_count(); ++unit) {
        const std::size_t entry = section_offset(image, 0) + 24 * unit;
        std::uint64_t offset;
        std::uint32_t mode;
        std::memcpy(&offset, &image[entry], 8);
        std::memcpy(&mode, &image[entry + 16], 4);
        if (mode != 5) continue;
        SCOPED_TRACE("format 1.3, unit " + std::to_string(unit));
        const std::string name = "unit " + std::to_string(unit) + ":";
        std::vector<std::uint8_t> bad = image;
        bad[section_offset(image, 2) + offset] = 1;  // flags[0]: frame 0 predicted in time
        reseal_unit(bad, unit);
        const auto f = Field::from_memory(bad.data(), bad.size(), BufferMode::borrow);
        const int first = int(unit / bricks) * field->frames_per_group();
        std::vector<float> frame(f->grid().voxel_count() * 3);
        expect_error([&] { f->decode_frame(first, frame.data()); }, {name.c_str(), "first frame"});
        std::vector<float> whole(std::size_t(f->brick() * f->brick() * f->brick() * 3 * f->frames_per_group()));
        expect_error([&] { f->decode_unit(unit % bricks, int(unit / bricks), whole.data()); },
                     {name.c_str(), "first frame"});
        ++tested;
    }
    EXPECT_GT(tested, 0u);
}

// The same in format 1.0's units (mode 0, one zstd frame for the unit): [varint 0][varint 0]
// [magic][descriptor 0][window][block header] then, in a raw block, the flags and the codes.
TEST(Asset, ForgedTimeFlagOnAGroupsFirstFrameIsRefusedInFormat10) {
    const std::string path = std::string(LOOPFIELD_FIELD_TEST_DATA) + "/turbulent_v1_0.lfld";
    std::vector<std::uint8_t> old;
    {
        std::ifstream in(path, std::ios::binary);
        old.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    ASSERT_FALSE(old.empty()) << path;
    const auto golden = Field::from_memory(old.data(), old.size(), BufferMode::copy);
    const std::size_t old_bricks = golden->unit_count() / std::size_t(golden->group_count());
    std::size_t tested_old = 0;
    for (std::size_t unit = 0; unit < golden->unit_count(); ++unit) {
        const std::size_t entry = section_offset(old, 0) + 24 * unit;
        std::uint64_t offset;
        std::uint32_t size, mode;
        std::memcpy(&offset, &old[entry], 8);
        std::memcpy(&size, &old[entry + 8], 4);
        std::memcpy(&mode, &old[entry + 16], 4);
        const std::uint8_t* p = &old[section_offset(old, 2) + offset];
        const bool raw_block = mode == 0 && size > 12 && p[0] == 0 && p[1] == 0 && p[6] == 0 && ((p[8] >> 1) & 3) == 0;
        if (!raw_block) continue;
        SCOPED_TRACE("format 1.0, unit " + std::to_string(unit));
        const std::string name = "unit " + std::to_string(unit) + ":";
        std::vector<std::uint8_t> bad = old;
        bad[section_offset(old, 2) + offset + 11] = 1;  // flags[0]
        reseal_unit(bad, unit);
        const auto f = Field::from_memory(bad.data(), bad.size(), BufferMode::borrow);
        const int first = int(unit / old_bricks) * f->frames_per_group();
        std::vector<float> frame(f->grid().voxel_count() * 3);
        expect_error([&] { f->decode_frame(first, frame.data()); }, {name.c_str(), "first frame"});
        ++tested_old;
    }
    EXPECT_GT(tested_old, 0u);
}

TEST(Asset, RefusesOffsetsSizesAndCountsThatDisagree) {
    const std::vector<std::uint8_t> image = bytes_of(*small_field());
    auto bad = image;
    poke<std::uint64_t>(bad, 136 + 24 * 2, std::uint64_t(1) << 62);  // payload offset far away
    expect_refused(bad, {"payload", "out of range"});
    bad = image;
    poke<std::uint64_t>(bad, 136 + 24 * 2 + 8, ~std::uint64_t(0) - 3);  // payload size overflowing
    expect_refused(bad, {"payload", "runs past"});
    bad = image;
    poke<std::uint64_t>(bad, 136 + 24 * 1, 3);  // provenance misaligned
    expect_refused(bad, {"provenance", "aligned"});
    bad = image;
    poke<std::int32_t>(bad, 24, 11);  // nx 10 -> 11: 3 bricks along x either way... so also K:
    poke<std::int32_t>(bad, 24, 13);  // nx 10 -> 13: 4 bricks, the table has 3
    expect_refused(bad, {"unit table", "need"});
    bad = image;
    poke<std::int32_t>(bad, 36, 12);  // K 7 -> 12: 4 groups, the table has 3
    expect_refused(bad, {"unit table", "K = 12"});
    bad = image;
    poke<std::int32_t>(bad, 36, 0);
    expect_refused(bad, {"header", "K"});
    bad = image;
    poke<std::uint64_t>(bad, 128, std::uint64_t(1) << 61);  // unit count overflowing the table size
    expect_refused(bad, {"unit table"});
    bad = image;
    poke<std::uint32_t>(bad, 80, 77);
    expect_refused(bad, {"header", "codec", "77"});
    bad = image;
    poke<std::int32_t>(bad, 84, 5);
    expect_refused(bad, {"header", "brick", "5"});
    bad = image;
    bad.push_back(0);
    expect_refused(bad, {"trailing"});
}

TEST(Asset, OpensWithoutDecoding) {
    // A corrupt unit payload is found when the unit is decoded (or by verify), not at open.
    std::vector<std::uint8_t> image = bytes_of(*small_field());
    image[image.size() - 3] ^= 0x10;
    const auto f = Field::from_memory(image.data(), image.size());
    EXPECT_EQ(f->frame_count(), 7);
    expect_error([&] { f->verify(); }, {"payload", "checksum"});
    std::vector<float> frame(f->grid().voxel_count() * 3);
    expect_error([&] { f->decode_frame(6, frame.data()); }, {"unit", "checksum"});
    expect_error([&] { f->decode_frame(7, frame.data()); }, {"frame 7", "[0, 7)"});
    expect_error([&] { f->decode_frame(0, nullptr); }, {"null"});
    expect_error([&] { Field::from_memory(nullptr, 10); }, {"null"});
}

}  // namespace
}  // namespace loopfield

namespace loopfield {
namespace {

// Files written by earlier encoders, kept in the repository: each still opens, verifies, and
// decodes to exactly the values its own release decoded it to (CRC-32 of the decoded frames,
// taken with that release), within its recorded error of the original.
TEST(Asset, ReadsTheCommittedFilesOfEveryFormatVersion) {
    const struct {
        const char* file;
        const char* format;
        const char* field;  // the synthetic field it holds (1.3: one whose frames are predicted in time)
        std::uint32_t decoded_crc;
    } golden[] = {{"turbulent_v1_0.lfld", "1.0 golden", "turbulent", 0xde69d9e1u},
                  {"turbulent_v1_1.lfld", "1.1 golden", "turbulent", 0xf267bf9fu},
                  {"turbulent_v1_2.lfld", "1.2 golden", "turbulent", 0xc19b42adu},
                  {"smooth_v1_3.lfld", "1.3 golden", "smooth", 0x2482e2b9u}};
    for (const auto& g : golden) {
        SCOPED_TRACE(g.file);
        const auto f = Field::open(std::string(LOOPFIELD_FIELD_TEST_DATA) + "/" + g.file);
        EXPECT_NO_THROW(f->verify());
        EXPECT_EQ(f->grid(), test::small_grid(10, 7, 5));
        EXPECT_EQ(f->frame_count(), 7);
        EXPECT_EQ(f->codec(), Codec::pred);
        EXPECT_NE(f->provenance_json().find(g.format), std::string::npos);
        const std::vector<Frame> decoded = f->decode_all();
        uLong crc = crc32(0L, Z_NULL, 0);
        for (const Frame& frame : decoded)
            crc = crc32(crc, reinterpret_cast<const Bytef*>(frame.data()), uInt(frame.size() * sizeof(glm::vec3)));
        EXPECT_EQ(std::uint32_t(crc), g.decoded_crc);
        const std::vector<Frame> original = synthetic::make(g.field, f->grid(), 7);
        // The generator's libm may round differently from the machine that wrote the file: a hair of slack.
        EXPECT_LE(test::max_error(original, decoded), f->max_rel_error() * f->max_speed() * (1 + 1e-4) + 1e-5);
        EXPECT_LE(f->max_rel_error(), 0.01);
    }
}

}  // namespace
}  // namespace loopfield
