// Codecs: names, option validation, and the error bound met on every voxel and frame.
#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "loopfield/codec.hpp"
#include "loopfield/field.hpp"
#include "loopfield/encoder.hpp"
#include "synthetic_fields.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

using test::expect_error;

TEST(Codec, NamesRoundTrip) {
    for (Codec c : all_codecs()) EXPECT_EQ(parse_codec(codec_name(c)), c);
    EXPECT_EQ(parse_codec("zfp"), Codec::zfp4d);
    EXPECT_EQ(all_codecs().size(), 7u);
    EXPECT_FALSE(codec_is_lossy(Codec::raw));
    EXPECT_FALSE(codec_is_lossy(Codec::half));
    EXPECT_TRUE(codec_is_lossy(Codec::pred));
    expect_error([] { parse_codec("lz4"); }, {"lz4", "pred", "raw"});
    expect_error([] { codec_name(Codec(42)); }, {"42"});
}

TEST(Codec, OptionsRefuseBadValues) {
    auto with = [](auto change) {
        EncodeOptions o;
        change(o);
        return o;
    };
    EXPECT_NO_THROW(EncodeOptions{}.validate());
    expect_error([&] { with([](EncodeOptions& o) { o.tolerance = 0.0; }).validate(); }, {"tolerance", "0"});
    expect_error([&] { with([](EncodeOptions& o) { o.tolerance = -0.01; }).validate(); }, {"tolerance", "-0.01"});
    expect_error([&] { with([](EncodeOptions& o) { o.tolerance = std::nan(""); }).validate(); }, {"tolerance", "nan"});
    expect_error([&] { with([](EncodeOptions& o) { o.tolerance = 1.5; }).validate(); }, {"tolerance", "1.5"});
    expect_error([&] { with([](EncodeOptions& o) { o.brick = 6; }).validate(); }, {"brick", "6"});
    expect_error([&] { with([](EncodeOptions& o) { o.brick = 128; }).validate(); }, {"brick", "128"});
    expect_error([&] { with([](EncodeOptions& o) { o.frames_per_group = 0; }).validate(); }, {"frames_per_group", "0"});
    expect_error([&] { with([](EncodeOptions& o) { o.threads = -1; }).validate(); }, {"threads", "-1"});
    expect_error([&] { with([](EncodeOptions& o) { o.zstd_level = 30; }).validate(); }, {"zstd_level", "30"});
    expect_error([&] { with([](EncodeOptions& o) { o.codec = Codec(99); }).validate(); }, {"99"});
    // Lossless codecs take no tolerance.
    EXPECT_NO_THROW(with([](EncodeOptions& o) { o.codec = Codec::raw, o.tolerance = 0.0; }).validate());
}

TEST(Codec, EncoderRefusesBadInput) {
    const Grid g = test::small_grid(5, 4, 3);
    EncodeOptions o;
    expect_error([&] { FieldEncoder(g, 0, 24.0, o); }, {"K", "0"});
    expect_error([&] { FieldEncoder(g, 4, 0.0, o); }, {"frame rate", "0"});
    expect_error([&] { FieldEncoder(g, 4, 24.0, o, "[1, 2]"); }, {"provenance", "JSON object"});
    Grid bad = g;
    bad.voxel_size = -1.0;
    expect_error([&] { FieldEncoder(bad, 4, 24.0, o); }, {"voxel size"});
    FieldEncoder enc(g, 2, 24.0, o);
    expect_error([&] { enc.add_frame(Frame(7)); }, {"frame 0", "7 voxels"});
    Frame nan_frame(g.voxel_count(), glm::vec3(0.0f));
    nan_frame[g.index(1, 2, 0)].y = std::numeric_limits<float>::quiet_NaN();
    expect_error([&] { enc.add_frame(nan_frame); }, {"frame 0", "(1, 2, 0)", "vy"});
    expect_error([&] { enc.finish(); }, {"0 frames added", "K = 2"});
    enc.add_frame(Frame(g.voxel_count(), glm::vec3(1.0f)));
    enc.add_frame(Frame(g.voxel_count(), glm::vec3(2.0f)));
    expect_error([&] { enc.add_frame(Frame(g.voxel_count())); }, {"frame 2", "K = 2"});
    EXPECT_EQ(enc.finish()->frame_count(), 2);
    expect_error([&] { encode_field(g, 24.0, {}, o); }, {"no frames"});
    EncodeOptions half;
    half.codec = Codec::half;
    expect_error([&] { encode_field(g, 24.0, {Frame(g.voxel_count(), glm::vec3(7e4f))}, half); }, {"half", "65504"});
}

struct BoundCase {
    const char* field;
    Codec codec;
    double tolerance;
};

class CodecBound : public ::testing::TestWithParam<BoundCase> {};

// Exhaustive: every voxel of every frame of a small grid whose bricks straddle the far faces.
TEST_P(CodecBound, MetOnEveryVoxel) {
    const BoundCase c = GetParam();
    const Grid g = test::small_grid(13, 10, 7);
    const int K = 11;
    const std::vector<Frame> frames = synthetic::make(c.field, g, K);
    EncodeOptions o;
    o.codec = c.codec;
    o.tolerance = c.tolerance;
    o.brick = 4;
    o.frames_per_group = 4;
    o.threads = 2;
    const auto field = encode_field(g, 30.0, frames, o, R"({"input": "synthetic"})");
    const std::vector<Frame> decoded = field->decode_all();
    const double vmax = test::max_speed(frames);
    const double err = test::max_error(frames, decoded);
    EXPECT_DOUBLE_EQ(field->max_speed(), vmax);
    if (c.codec == Codec::raw) {
        EXPECT_EQ(err, 0.0);
    } else if (c.codec == Codec::half) {
        for (std::size_t k = 0; k < frames.size(); ++k)
            for (std::size_t i = 0; i < frames[k].size(); ++i)
                for (int a = 0; a < 3; ++a)
                    ASSERT_EQ(decoded[k][i][a], float(_Float16(frames[k][i][a]))) << "frame " << k << " voxel " << i;
    } else {
        EXPECT_LE(err, c.tolerance * vmax) << c.field << " " << codec_name(c.codec);
        EXPECT_LE(field->max_rel_error(), c.tolerance);
        EXPECT_NEAR(field->max_rel_error() * vmax, err, 1e-6 * vmax + 1e-300);
        // pred's decoder rebuilds exactly what its encoder predicted from, so no unit has to fall
        // back to exact values (a decoder that drifted would, where its errors add up).
        if (c.codec == Codec::pred) EXPECT_EQ(field->unit_counts().exact, 0u) << c.field;
    }
    EXPECT_GE(field->rms_rel_error(), 0.0);
    EXPECT_LE(field->rms_rel_error(), field->max_rel_error());
    // One frame decoded alone equals the same frame decoded with all the others.
    std::vector<float> one(g.voxel_count() * 3);
    field->decode_frame(K - 2, one.data(), 1);
    for (std::size_t i = 0; i < g.voxel_count(); ++i)
        for (int a = 0; a < 3; ++a) ASSERT_EQ(one[3 * i + a], decoded[K - 2][i][a]);
}

std::vector<BoundCase> bound_cases() {
    std::vector<BoundCase> cases;
    for (const char* f : {"smooth", "turbulent", "plume", "discontinuous", "constant", "single", "large", "small"})
        for (Codec c : all_codecs()) {
            if (c == Codec::half && std::string(f) == "large") continue;  // beyond float16: refused (tested above)
            if (codec_is_lossy(c))
                for (double t : {0.01, 0.001}) cases.push_back({f, c, t});
            else
                cases.push_back({f, c, 0.0});
        }
    return cases;
}

INSTANTIATE_TEST_SUITE_P(AllFieldsAllCodecs, CodecBound, ::testing::ValuesIn(bound_cases()),
                         [](const ::testing::TestParamInfo<BoundCase>& info) {
                             return std::string(info.param.field) + "_" + codec_name(info.param.codec) + "_" +
                                    std::to_string(int(std::lround(info.param.tolerance * 1e4)));
                         });

TEST(Codec, StreamingEncoderMeetsTheBound) {
    // Streamed frames: the largest speed arrives last, so early groups use a smaller reference.
    const Grid g = test::small_grid(9, 8, 6);
    std::vector<Frame> frames = synthetic::turbulent(g, 9);
    for (std::size_t k = 0; k < frames.size(); ++k)
        for (glm::vec3& v : frames[k]) v *= float(1 + k);
    EncodeOptions o;
    o.tolerance = 0.01;
    o.brick = 4;
    o.frames_per_group = 2;
    FieldEncoder enc(g, 9, 24.0, o);
    for (const Frame& f : frames) enc.add_frame(f);
    const auto field = enc.finish();
    EXPECT_LE(test::max_error(frames, field->decode_all()), 0.01 * test::max_speed(frames));
    EXPECT_EQ(field->frames_in_group(4), 1);
}

TEST(Codec, GroupsSpilledToAFileGiveTheSameAsset) {
    // A group larger than max_group_bytes is read back from a temporary file one layer of bricks
    // at a time: the asset must be byte for byte the one encoded from memory, for a grid whose
    // last brick layer is partial and a K whose last group is short.
    const Grid g = test::small_grid(9, 7, 10);
    const std::vector<Frame> frames = synthetic::turbulent(g, 11);
    for (const Codec codec : {Codec::pred, Codec::zfp4d, Codec::quant8, Codec::raw}) {
        EncodeOptions o;
        o.codec = codec;
        o.brick = 4;
        o.frames_per_group = 4;
        o.threads = 2;
        const auto in_memory = encode_field(g, 24.0, frames, o);
        o.max_group_bytes = 1;
        const auto spilled = encode_field(g, 24.0, frames, o);
        ASSERT_EQ(in_memory->byte_size(), spilled->byte_size()) << codec_name(codec);
        EXPECT_EQ(std::memcmp(in_memory->data(), spilled->data(), spilled->byte_size()), 0) << codec_name(codec);
    }
}

TEST(Codec, QuietUnitsAreConstant) {
    const Grid g = test::small_grid(32, 32, 32);
    EncodeOptions o;
    o.brick = 8;
    const auto field = encode_field(g, 24.0, synthetic::plume(g, 8), o);
    const Field::UnitCounts counts = field->unit_counts();
    EXPECT_GT(counts.constant, 0u);
    EXPECT_GT(counts.coded, 0u);
    EXPECT_EQ(counts.constant + counts.coded + counts.exact, field->unit_count());
}

TEST(Codec, PredBeatsZfpOnSmoothFields) {
    const Grid g = test::small_grid(32, 32, 32);
    const std::vector<Frame> frames = synthetic::smooth(g, 16);
    EncodeOptions o;
    o.tolerance = 0.01;
    const double pred = encode_field(g, 24.0, frames, o)->compression_ratio();
    o.codec = Codec::zfp4d;
    const double zfp = encode_field(g, 24.0, frames, o)->compression_ratio();
    EXPECT_GT(pred, zfp);
}

}  // namespace
}  // namespace loopfield
