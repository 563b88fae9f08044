// `loopfield export INPUT --format exr|vf|fga|vdb|npy|gltf --out DIR`: a baked loop (.lfld) or any
// input sequence written as one file per frame in the formats engines and DCC tools import.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>

#include <glm/geometric.hpp>

#include "commands.hpp"
#include "input.hpp"
#include "loopfield/error.hpp"
#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/flowline.hpp"
#include "loopfield/provenance.hpp"
#include "loopfield/io/box_frame.hpp"
#include "loopfield/io/engine_formats.hpp"
#include "loopfield/io/exr.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/io/gltf.hpp"
#include "loopfield/io/npy.hpp"
#include "loopfield/io/streamline.hpp"
#include "option_checks.hpp"
#ifdef LOOPFIELD_HAVE_OPENVDB
#include "loopfield/io/vdb.hpp"
#endif

namespace loopfield::cli {
namespace {

struct ExportArgs {
    InputOptions input;
    std::string format;
    std::string out;
    std::string name;
    std::vector<int> resample;
    std::string exr_pixel = "float";
    std::string exr_compression = "none";
    int atlas_tiles_x = 0;
    bool binary_gltf = false;
    int streamlines = 8;
    double time = 0.0;
    std::string flowline_file, flowline_node;
    int blocks = 0, block_size = 0;
    float vdb_tolerance = 0.0f;
    bool vdb_half = false;
    int threads = 0;
};

// An option that applies to one --format only (the format is named in its help text too).
struct FormatOption {
    const CLI::Option* option;
    const char* format;
};

// The frames to export, whether a baked loop or an input sequence.
struct ExportSource {
    Grid grid;
    double fps = 24.0;
    int count = 0;
    int loop_length = 0;  // K for a baked loop, 0 for an input sequence
    std::function<Frame(int)> frame;
    std::function<glm::dvec3(const glm::dvec3&)> velocity_at_time;  // for streamlines at --time
    std::string provenance_json;
};

bool is_asset(const std::string& path) { return io::lower_extension(path) == "lfld"; }

ExportSource open_source(const ExportArgs& a) {
    ExportSource s;
    if (is_asset(a.input.path)) {
        std::shared_ptr<const Field> field = Field::open(a.input.path);
        s.grid = field->grid();
        s.fps = field->fps();
        s.count = s.loop_length = field->frame_count();
        s.provenance_json = field->provenance_json();
        s.frame = [field, threads = a.threads](int k) {
            Frame f(field->grid().voxel_count());
            field->decode_frame(k, reinterpret_cast<float*>(f.data()), threads);  // glm::vec3 is three packed floats
            return f;
        };
        auto sampler = std::make_shared<Sampler>(field);
        const double t = a.time;
        s.velocity_at_time = [sampler, t](const glm::dvec3& p) { return glm::dvec3(sampler->sample(t, p)); };
        return s;
    }
    auto seq = std::make_shared<Sequence>(load_input(a.input));
    s.grid = seq->grid;
    s.fps = seq->fps;
    s.count = seq->frame_count();
    s.frame = [seq](int k) { return seq->frames[std::size_t(k)]; };
    // Frames floor(t) and floor(t) + 1 blended linearly, like a loop's time sampling, but clamped at the
    // ends rather than wrapped: an input sequence does not loop.
    const double t = std::clamp(a.time, 0.0, double(s.count - 1));
    const int k0 = int(std::floor(t)), k1 = std::min(k0 + 1, s.count - 1);
    const double w = t - double(k0);
    s.velocity_at_time = [seq, k0, k1, w](const glm::dvec3& p) {
        const glm::dvec3 v0(io::sample_trilinear(seq->grid, seq->frames[std::size_t(k0)], p));
        if (w == 0.0) return v0;
        const glm::dvec3 v1(io::sample_trilinear(seq->grid, seq->frames[std::size_t(k1)], p));
        return (1.0 - w) * v0 + w * v1;
    };
    return s;
}

// --- glTF debug scene ---------------------------------------------------------------------------

// The bake's flow line and blocks as the asset's provenance records them; returns the block size.
int scene_from_provenance(const ExportSource& s, const std::string& path, io::DebugScene& scene) {
    const Provenance p = parse_provenance(s.provenance_json, path);
    if (!p.staggered())
        throw Error(path + ": the asset's provenance holds no flow line (a simple or crossfade bake?); give "
                           "--flowline-file to draw one");
    scene.flowline = p.flowline;
    scene.blocks = p.blocks;
    return p.block_size;
}

// Seeds spread around the flow line: n points along it, each pushed off the line by `radius`
// in a direction turning by the golden angle from one seed to the next.
std::vector<glm::dvec3> streamline_seeds(const FlowLine& line, int n, double radius) {
    std::vector<glm::dvec3> seeds;
    if (n < 1) return seeds;
    const std::vector<glm::dvec3> pts = points_along(line, n + 2);
    for (int i = 1; i <= n; ++i) {
        const glm::dvec3 t = glm::normalize(pts[std::size_t(i + 1)] - pts[std::size_t(i - 1)]);
        const glm::dvec3 axis = std::fabs(t.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        const glm::dvec3 u = glm::normalize(glm::cross(t, axis)), w = glm::cross(t, u);
        const double angle = 2.399963229728653 * i;
        seeds.push_back(pts[std::size_t(i)] + radius * (std::cos(angle) * u + std::sin(angle) * w));
    }
    return seeds;
}

void export_gltf(const ExportArgs& a, const ExportSource& s, const std::string& dir) {
    const std::string path = dir + "/" + a.name + (a.binary_gltf ? ".glb" : ".gltf");
    io::DebugScene scene;
    scene.grid = s.grid;
    scene.title = "loopfield: " + a.input.path;
    int block_size = 0;  // 0: no blocks drawn
    if (!a.flowline_file.empty()) {
        scene.flowline = io::read_gltf_flowline(a.flowline_file, a.flowline_node);
        if (a.blocks > 0) {
            block_size = std::max(1, a.block_size);
            scene.blocks = place_blocks(s.grid, scene.flowline, a.blocks, block_size);
        }
    } else if (!s.provenance_json.empty()) {
        block_size = scene_from_provenance(s, a.input.path, scene);
    } else {
        throw Error(a.input.path + ": the asset records no provenance; give --flowline-file to draw a flow line");
    }
    // Seeds sit half a block (or two voxels) off the line, so the streamlines show the flow around it.
    const double radius = (block_size > 0 ? 0.5 * double(block_size) : 2.0) * s.grid.voxel_size;
    const glm::dvec3 lo = s.grid.bounds_min(), hi = s.grid.bounds_max();
    for (const glm::dvec3& seed : streamline_seeds(scene.flowline, a.streamlines, radius)) {
        if (glm::any(glm::lessThan(seed, lo)) || glm::any(glm::greaterThan(seed, hi))) continue;
        scene.streamlines.push_back(io::trace_streamline(s.velocity_at_time, seed, s.grid));
    }
    io::write_gltf_debug_scene(path, scene);
    std::printf("wrote   %s: domain, flow line (%zu points), %zu blocks, %zu streamlines at t = %g\n", path.c_str(),
                scene.flowline.points.size(), scene.blocks.size(), scene.streamlines.size(), a.time);
}

// --- per-frame formats --------------------------------------------------------------------------

io::ExrWriteOptions exr_options(const ExportArgs& a) {
    io::ExrWriteOptions o;
    o.pixel_type = a.exr_pixel == "half" ? io::ExrPixelType::half : io::ExrPixelType::float32;
    const std::map<std::string, io::ExrCompression> codecs = {{"none", io::ExrCompression::none},
                                                              {"rle", io::ExrCompression::rle},
                                                              {"zips", io::ExrCompression::zips},
                                                              {"zip", io::ExrCompression::zip},
                                                              {"piz", io::ExrCompression::piz}};
    o.compression = codecs.at(a.exr_compression);
    o.tiles_x = a.atlas_tiles_x;
    return o;
}

// Options given for another format than --format, and combinations the command line alone rules out.
void check_options_apply(const ExportArgs& a, const std::vector<FormatOption>& format_options) {
    for (const FormatOption& o : format_options)
        if (o.option->count() > 0 && a.format != o.format)
            throw UsageError("export: " + o.option->get_name() + " applies to --format " + o.format +
                             " only, not --format " + a.format);
    if (a.format != "gltf") return;
    if (!a.resample.empty()) throw UsageError("export: --resample does not apply to --format gltf");
    if (!a.flowline_file.empty()) return;
    if (!is_asset(a.input.path))
        throw UsageError("export: --format gltf from input frames needs --flowline-file (and --blocks, --block-size)");
    if (a.blocks > 0 || a.block_size > 0 || !a.flowline_node.empty())
        throw UsageError("export: --flowline-node, --blocks and --block-size apply to --flowline-file");
}

void run_export(const ExportArgs& a_in, const std::vector<FormatOption>& format_options) {
    check_options_apply(a_in, format_options);
    ExportArgs a = a_in;
    const ExportSource s = open_source(a);
    if (a.name.empty()) a.name = is_asset(a.input.path) ? std::filesystem::path(a.input.path).stem().string() : "frame";
    std::error_code ec;
    std::filesystem::create_directories(a.out, ec);
    if (!std::filesystem::is_directory(a.out)) throw Error(a.out + ": cannot create the output directory");
    std::printf("input   %s: %d frames%s, %s, %g fps\n", a.input.path.c_str(), s.count,
                s.loop_length ? " (a baked loop)" : "", describe(s.grid).c_str(), s.fps);
    if (a.format == "gltf") return export_gltf(a, s, a.out);

    const bool resampling = !a.resample.empty();
    const glm::ivec3 dims = resampling ? glm::ivec3(a.resample[0], a.resample[1], a.resample[2]) : s.grid.dims;
    const std::string what = "--resample " + std::to_string(dims.x) + "," + std::to_string(dims.y) + "," +
                             std::to_string(dims.z);
    // The frame to write, on the output grid (box for .fga/.vf; cubic-voxel grid for the others).
    auto output = [&](int k) {
        Frame f = s.frame(k);
        return resampling ? io::resample_trilinear(s.grid, f, dims) : io::box_frame(s.grid, std::move(f));
    };
    auto output_grid = [&](const io::BoxFrame& box) { return resampling ? io::cubic_grid(box, what) : s.grid; };
    if (a.format == "fga" && glm::any(glm::greaterThan(dims, glm::ivec3(io::kUnrealFgaMaxAxis))))
        std::fprintf(stderr,
                     "loopfield: warning: %d x %d x %d exceeds Unreal's %d voxels per axis for .fga vector fields; "
                     "use --resample to fit\n",
                     dims.x, dims.y, dims.z, io::kUnrealFgaMaxAxis);

    if (a.format == "npy") {
        Sequence seq;
        seq.fps = s.fps;
        for (int k = 0; k < s.count; ++k) {
            io::BoxFrame box = output(k);
            seq.grid = output_grid(box);
            seq.frames.push_back(std::move(box.frame));
        }
        const std::string path = a.out + "/" + a.name + ".npy";
        io::write_npy(path, seq);
        std::printf("wrote   %s (%d frames, %s)\n", path.c_str(), s.count, describe(seq.grid).c_str());
        return;
    }
    const std::string pattern = a.out + "/" + a.name + ".%04d." + a.format;
    const io::ExrWriteOptions exr = exr_options(a);
    Progress progress("export");
    for (int k = 0; k < s.count; ++k) {
        const std::string path = io::frame_file_name(pattern, k);
        const io::BoxFrame box = output(k);
        if (a.format == "exr") {
            io::write_exr_frame(path, output_grid(box), box.frame, {s.fps, s.loop_length, s.loop_length ? k : -1}, exr);
        } else if (a.format == "vf") {
            io::write_vf(path, box.dims, box.frame);
        } else if (a.format == "fga") {
            io::write_fga(path, box);
        } else if (a.format == "vdb") {
#ifdef LOOPFIELD_HAVE_OPENVDB
            io::VdbWriteOptions vdb;
            vdb.fps = s.fps;
            vdb.loop_length = s.loop_length;
            vdb.frame_index = k;
            vdb.tolerance = a.vdb_tolerance;
            vdb.half_float = a.vdb_half;
            io::write_vdb_frame(path, output_grid(box), box.frame, vdb);
#else
            throw Error("export: this loopfield was built without OpenVDB; --format vdb is not available");
#endif
        }
        progress.update(k + 1, s.count);
    }
    std::printf("wrote   %d files %s .. %s (%d x %d x %d)\n", s.count, io::frame_file_name(pattern, 0).c_str(),
                io::frame_file_name(pattern, s.count - 1).c_str(), dims.x, dims.y, dims.z);
}

void add_export_command(CLI::App& app) {
    auto a = std::make_shared<ExportArgs>();
    CLI::App* cmd = app.add_subcommand(
        "export", "Write a baked loop (.lfld) or input frames as EXR atlases, Unity .vf, Unreal .fga, VDB, .npy, or a "
                  "glTF debug scene of the bake");
    cmd->footer("Examples:\n"
                "  loopfield export loop.lfld --format exr --out exr/ --exr-pixel half --exr-compression zip\n"
                "  loopfield export loop.lfld --format vdb --out vdb/ --vdb-tolerance 0.01 --threads 4\n"
                "  loopfield export loop.lfld --format gltf --out scene/ --streamlines 16\n"
                "Options named after a format (--exr-*, --vdb-*, glTF's) apply to that --format only.");
    add_input_options(*cmd, a->input);
    CLI::Option* input = cmd->get_option("INPUT");
    std::string frames = input->get_description();
    if (!frames.empty()) frames[0] = char(std::tolower(static_cast<unsigned char>(frames[0])));
    input->description("A baked loop (.lfld), or " + frames);
    cmd->add_option("--format", a->format, "exr | vf | fga | vdb | npy | gltf")
        ->required()
        ->check(CLI::IsMember({"exr", "vf", "fga", "vdb", "npy", "gltf"}));
    cmd->add_option("--out", a->out, "Output directory (created if missing)")->required();
    cmd->add_option("--name", a->name, "File name stem: NAME.0000.exr ... (default: the .lfld's stem, or 'frame')");
    cmd->add_option("--resample", a->resample, "Resample every frame to nx,ny,nz voxels over the same box (trilinear)")
        ->delimiter(',')
        ->expected(3)
        ->check(CLI::Range(1, 65535));
    std::vector<FormatOption> format_options;
    auto for_format = [&format_options](const char* format, CLI::Option* option) {
        format_options.push_back({option, format});
    };
    for_format("exr", cmd->add_option("--exr-pixel", a->exr_pixel, "EXR pixel type: half | float")
                          ->check(CLI::IsMember({"half", "float"}))
                          ->capture_default_str());
    for_format("exr", cmd->add_option("--exr-compression", a->exr_compression,
                                      "EXR compression, all lossless: none | rle | zips | zip | piz (zip pays off for "
                                      "half pixels)")
                          ->check(CLI::IsMember({"none", "rle", "zips", "zip", "piz"}))
                          ->capture_default_str());
    for_format("exr", cmd->add_option("--atlas-tiles-x", a->atlas_tiles_x,
                                      "EXR atlas tiles per row (default: a near-square atlas)")
                          ->check(whole_number_at_least(1)));
    add_quiet_flag(*cmd);
    add_threads_option(*cmd, a->threads, "Decoding threads, for a baked loop");
    for_format("gltf", cmd->add_flag("--glb", a->binary_gltf, "glTF: write binary .glb instead of .gltf"));
    for_format("gltf", cmd->add_option("--streamlines", a->streamlines,
                                       "glTF: streamlines traced from seeds along the flow line")
                           ->check(whole_number_at_least(0))
                           ->capture_default_str());
    for_format("gltf", cmd->add_option("--time", a->time,
                                       "glTF: the time (frames) whose field the streamlines follow: a baked loop "
                                       "wraps it and blends its two nearest frames; input frames blend frames "
                                       "floor(t) and floor(t) + 1, clamped to the first and last")
                           ->check(finite_number())
                           ->capture_default_str());
    for_format("gltf", cmd->add_option("--flowline-file", a->flowline_file,
                                       "glTF: the flow line (.gltf/.glb), instead of the bake's"));
    for_format("gltf", cmd->add_option("--flowline-node", a->flowline_node,
                                       "glTF: node or mesh name of the line in --flowline-file"));
    for_format("gltf", cmd->add_option("--blocks", a->blocks, "glTF with --flowline-file: blocks to draw along the line")
                           ->check(whole_number_at_least(0)));
    for_format("gltf", cmd->add_option("--block-size", a->block_size, "glTF with --flowline-file: block side in voxels")
                           ->check(whole_number_at_least(1)));
    for_format("vdb", cmd->add_option("--vdb-tolerance", a->vdb_tolerance,
                                      "VDB: voxels with |v| <= T stay inactive (background 0); the rest are stored "
                                      "exactly")
                          ->check(number_at_least(0.0))
                          ->capture_default_str());
    for_format("vdb", cmd->add_flag("--vdb-half", a->vdb_half,
                                    "VDB: store 16-bit floats (half the size, ~3 decimal digits)"));
    cmd->callback([a, format_options] { run_export(*a, format_options); });
}

const CommandRegistrar export_registrar{"export", add_export_command};

}  // namespace
}  // namespace loopfield::cli
