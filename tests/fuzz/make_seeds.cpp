// Writes the fuzz targets' seed corpora: small valid files made by the project's own writers,
// one folder per target under the directory given (make_seeds OUT).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "loopfield/codec.hpp"
#include "loopfield/error.hpp"
#include "loopfield/field.hpp"
#include "loopfield/encoder.hpp"
#include "loopfield/grid.hpp"
#include "loopfield/io/box_frame.hpp"
#include "loopfield/io/engine_formats.hpp"
#include "loopfield/io/exr.hpp"
#include "loopfield/io/gltf.hpp"
#include "loopfield/io/npy.hpp"
#if defined(LOOPFIELD_HAVE_OPENVDB)
#include "loopfield/io/vdb.hpp"
#endif

namespace fs = std::filesystem;
using namespace loopfield;

namespace {

// A smooth looping field (frame K would equal frame 0), zero in one corner so that some
// units are constant.
std::vector<Frame> frames(const Grid& g, int K) {
    std::vector<Frame> out(std::size_t(K), Frame(g.voxel_count()));
    for (int k = 0; k < K; ++k)
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x) {
                    const double ph = 6.283185307179586 * k / K, u = double(x) / g.dims.x, v = double(y) / g.dims.y,
                                 w = double(z) / g.dims.z;
                    glm::vec3 val(float(std::sin(6.28 * (u + 0.5 * w) + ph)), float(0.7 * std::cos(6.28 * v + ph)),
                                  float(0.5 + 0.3 * std::sin(6.28 * (u + v + w) - ph)));
                    if (x >= 4 && y >= 4 && z >= 4) val = glm::vec3(0.0f);
                    out[std::size_t(k)][g.index(x, y, z)] = val;
                }
    return out;
}

void text(const fs::path& path, const std::string& s) {
    std::ofstream(path, std::ios::binary) << s;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUT\n", argv[0]);
        return 2;
    }
    const fs::path out = argv[1];
    for (const char* t : {"lfld", "capi", "npy", "exr", "gltf", "vf", "fga", "vdb", "options"})
        fs::create_directories(out / t);
    try {
        // .lfld: every codec, two brick sizes (clipped far bricks, several groups, a shorter last one).
        Grid g;
        g.dims = {9, 6, 5};
        g.origin = {-1.0, 0.5, 2.0};
        g.voxel_size = 0.25;
        const std::vector<Frame> loop = frames(g, 5);
        for (Codec c : all_codecs())
            for (int brick : {4, 8}) {
                EncodeOptions o;
                o.codec = c;
                o.brick = brick;
                o.frames_per_group = brick == 4 ? 2 : 8;
                o.tolerance = 0.01;
                o.threads = 1;
                o.zstd_level = 3;
                const auto field = encode_field(g, 24.0, loop, o, R"({"input": "fuzz seed", "K": 5})");
                const std::string name = std::string(codec_name(c)) + "_b" + std::to_string(brick) + ".lfld";
                field->save((out / "lfld" / name).string());
                field->save((out / "capi" / name).string());
            }
        {
            // One voxel, one frame.
            Grid one;
            EncodeOptions o;
            o.codec = Codec::pred;
            o.brick = 4;
            o.threads = 1;
            const auto field = encode_field(one, 30.0, {Frame{glm::vec3(1.0f, -2.0f, 0.5f)}}, o);
            field->save((out / "lfld" / "one_voxel.lfld").string());
            field->save((out / "capi" / "one_voxel.lfld").string());
        }

        // .npy: two frames, and one frame of one voxel.
        Grid small;
        small.dims = {3, 2, 2};
        Sequence seq{small, 24.0, frames(small, 2)};
        io::write_npy((out / "npy" / "small.npy").string(), seq);
        Sequence one{Grid{}, 24.0, {Frame{glm::vec3(0.25f, 0.5f, -1.0f)}}};
        io::write_npy((out / "npy" / "one.npy").string(), one);

        // EXR atlases: half and float, the lossless codecs, a loop frame.
        Grid eg;
        eg.dims = {3, 2, 5};
        const Frame ef = frames(eg, 3)[1];
        int i = 0;
        for (io::ExrPixelType type : {io::ExrPixelType::half, io::ExrPixelType::float32})
            for (io::ExrCompression comp : {io::ExrCompression::none, io::ExrCompression::rle, io::ExrCompression::zips,
                                            io::ExrCompression::zip, io::ExrCompression::piz}) {
                io::ExrWriteOptions o;
                o.pixel_type = type;
                o.compression = comp;
                o.tiles_x = 1 + i % 3;
                io::ExrFrameMeta meta;
                meta.loop_length = i % 2 ? 3 : 0;
                meta.loop_frame = i % 2 ? 1 : -1;
                io::write_exr_frame((out / "exr" / ("frame" + std::to_string(i++) + ".exr")).string(), eg, ef, meta, o);
            }

        // glTF flow lines: .gltf (embedded buffer) and .glb; a debug scene (several lines).
        FlowLine line;
        line.points = {{0.0, 0.0, 0.0}, {1.0, 0.5, 0.0}, {2.0, 0.5, 1.0}, {3.0, 1.5, 1.0}};
        io::write_gltf_flowline((out / "gltf" / "line.gltf").string(), line);
        io::write_gltf_flowline((out / "gltf" / "line.glb").string(), line, "other");
        io::DebugScene scene;
        scene.grid = eg;
        scene.flowline = line;
        scene.streamlines = {{{0.1, 0.1, 0.1}, {0.5, 0.4, 0.2}}};
        io::write_gltf_debug_scene((out / "gltf" / "scene.gltf").string(), scene);
        io::write_gltf_debug_scene((out / "gltf" / "scene.glb").string(), scene);

        // Unity .vf and Unreal .fga.
        io::write_vf((out / "vf" / "small.vf").string(), small.dims, seq.frames[0]);
        io::write_vf((out / "vf" / "one.vf").string(), {1, 1, 1}, one.frames[0]);
        io::write_fga((out / "fga" / "small.fga").string(), io::box_frame(small, seq.frames[1]));
        io::write_fga((out / "fga" / "one.fga").string(), io::box_frame(Grid{}, one.frames[0]));

#if defined(LOOPFIELD_HAVE_OPENVDB)
        io::VdbWriteOptions vo;
        io::write_vdb_frame((out / "vdb" / "frame_0001.vdb").string(), eg, ef, vo);
        vo.half_float = true;
        vo.loop_length = 3;
        vo.frame_index = 1;
        vo.tolerance = 0.3f;
        io::write_vdb_frame((out / "vdb" / "half_0001.vdb").string(), eg, ef, vo);
#endif
    } catch (const Error& e) {
        std::fprintf(stderr, "make_seeds: %s\n", e.what());
        return 1;
    }

    // The option parsers: the selector byte (see fuzz_options.cpp), then the text.
    const std::vector<std::pair<char, std::string>> options = {
        {0, "pred"},      {0, "zfp"},       {0, "quant16"},  {1, "staggered"}, {1, "crossfade"},
        {2, "smooth"},    {3, "nearest"},   {3, "blend"},    {4, "flow"},      {5, "adaptive"},
        {6, "1,2,3,40,50,60"}, {6, "resolution"}};
    int n = 0;
    for (const auto& [which, s] : options) text(out / "options" / ("opt" + std::to_string(n++)), std::string(1, which) + s);
    {
        // A flow line: selector 7, n, count, block size, point count, points, fractions.
        std::string b(1, char(7));
        b += char(9), b += char(4), b += char(6), b += char(3);
        auto put = [&](double v) { b.append(reinterpret_cast<const char*>(&v), 8); };
        for (double v : {1.0, 1.0, 1.0, 6.0, 4.0, 3.0, 11.0, 7.0, 5.0}) put(v);
        for (double v : {0.0, 0.3, 1.0}) put(v);
        text(out / "options" / "flowline", b);
    }
    return 0;
}
