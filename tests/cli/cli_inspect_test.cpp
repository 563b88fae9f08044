// The tool around the bake: `sample`, `bake --dry-run` and its warnings, `--quiet`.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "loopfield/io/npy.hpp"
#include "test_util.hpp"

using namespace loopfield;
using json = nlohmann::json;

namespace {

// 12 frames of 2 x 2 x 8 voxels (voxel size 0.5 when read so); frame f holds (f, z, x + 2 y) at voxel (x, y, z).
std::string write_ramp(const std::string& name) {
    Sequence in;
    in.grid.dims = {2, 2, 8};
    for (int f = 0; f < 12; ++f) {
        Frame frame(in.grid.voxel_count());
        for (int z = 0; z < 8; ++z)
            for (int y = 0; y < 2; ++y)
                for (int x = 0; x < 2; ++x) frame[in.grid.index(x, y, z)] = glm::vec3(float(f), float(z), float(x + 2 * y));
        in.frames.push_back(frame);
    }
    const std::string path = test_tmp(name);
    io::write_npy(path, in);
    return path;
}

// A rising 3 x 3 column centred on voxel (5, 3) of a 12 x 8 x 16 grid, still air elsewhere, 12 frames.
std::string write_column(const std::string& name) {
    Sequence in;
    in.grid.dims = {12, 8, 16};
    for (int f = 0; f < 12; ++f) {
        Frame frame(in.grid.voxel_count(), glm::vec3(0.0f));
        for (int z = 0; z < 16; ++z)
            for (int y = 2; y <= 4; ++y)
                for (int x = 4; x <= 6; ++x)
                    frame[in.grid.index(x, y, z)] = glm::vec3(0.05f * float(x - 5), 0.0f, 1.0f + 0.02f * float((f * 7 + z) % 5));
        in.frames.push_back(frame);
    }
    const std::string path = test_tmp(name);
    io::write_npy(path, in);
    return path;
}

// An (N, 3) .npy of `points` as float64 ("<f8"), or with another shape when `columns` is not 3.
void write_points_f8(const std::string& path, const std::vector<double>& values, int columns = 3) {
    std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + std::to_string(values.size() / columns) +
                         ", " + std::to_string(columns) + "), }";
    header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
    header += '\n';
    std::ofstream out(path, std::ios::binary);
    out.write("\x93NUMPY\x01\x00", 8);
    const unsigned char len[2] = {static_cast<unsigned char>(header.size() & 0xff), static_cast<unsigned char>(header.size() >> 8)};
    out.write(reinterpret_cast<const char*>(len), 2);
    out << header;
    out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * sizeof(double)));
}

// An (N, 3) float32 .npy as `sample --out` writes it: its shape text and values.
std::vector<float> read_vectors_f4(const std::string& path, std::string* shape) {
    const std::string bytes = read_text(path);
    EXPECT_EQ(bytes.substr(0, 6), "\x93NUMPY");
    const std::size_t header_len = std::size_t(static_cast<unsigned char>(bytes[8])) |
                                   std::size_t(static_cast<unsigned char>(bytes[9])) << 8;
    const std::string header = bytes.substr(10, header_len);
    EXPECT_NE(header.find("'descr': '<f4'"), std::string::npos) << header;
    const std::size_t at = header.find("'shape': (");
    *shape = header.substr(at + 9, header.find(')', at) - at - 8);
    std::vector<float> values((bytes.size() - 10 - header_len) / 4);
    std::memcpy(values.data(), bytes.data() + 10 + header_len, values.size() * 4);
    EXPECT_EQ((10 + header_len) % 64, 0u);
    return values;
}

// "x y z vx vy vz" lines.
std::vector<std::array<double, 6>> parse_sample_lines(const std::string& text) {
    std::vector<std::array<double, 6>> rows;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        std::istringstream s(line);
        std::array<double, 6> r{};
        for (double& v : r) s >> v;
        if (s) rows.push_back(r);
    }
    return rows;
}

}  // namespace

TEST(CliSample, VoxelCentresGiveTheDecodedFrames) {
    const std::string input = write_ramp("sample_in.npy"), asset = test_tmp("sample.lfld");
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --voxel-size 0.5 --out " + asset +
                             " --loop 3 --blocks 4 --block-size 2 --codec raw --flowline \"0.5,0.5,0.5 0.5,0.5,3.5\"",
                         &log))
        << log;
    ASSERT_EQ(0, run_cli("decode " + asset + " --out " + test_tmp("sample_decoded.npy"), &log)) << log;
    const Sequence decoded = io::read_npy(test_tmp("sample_decoded.npy"), Grid{{1, 1, 1}, {0, 0, 0}, 0.5});
    ASSERT_EQ(decoded.frame_count(), 3);

    // Every voxel centre, at t = 1 (a frame) and t = 1.5 (halfway to the next).
    std::string points;
    std::vector<double> flat;
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x) {
                const glm::dvec3 c = decoded.grid.voxel_center(x, y, z);
                points += (points.empty() ? "" : " ") + std::to_string(c.x) + "," + std::to_string(c.y) + "," + std::to_string(c.z);
                flat.insert(flat.end(), {c.x, c.y, c.z});
            }
    std::string out, err;
    ASSERT_EQ(0, run_cli_split("sample " + asset + " --t 1 --points \"" + points + "\"", &out, &err)) << err;
    auto rows = parse_sample_lines(out);
    ASSERT_EQ(rows.size(), 32u) << out;
    for (int z = 0, i = 0; z < 8; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x, ++i) {
                const glm::vec3 want = decoded.frames[1][decoded.grid.index(x, y, z)];
                for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(float(rows[std::size_t(i)][std::size_t(3 + a)]), want[a]) << "voxel " << i;
            }
    ASSERT_EQ(0, run_cli_split("sample " + asset + " --t 1.5 --points \"" + points + "\" --json", &out, &err)) << err;
    const json j = json::parse(out);
    ASSERT_EQ(j["velocities"].size(), 32u);
    EXPECT_EQ(j["t"], 1.5);
    EXPECT_EQ(j["border"], "clamp");
    for (int i = 0; i < 32; ++i)
        for (int a = 0; a < 3; ++a)
            EXPECT_NEAR(j["velocities"][std::size_t(i)][std::size_t(a)].get<double>(),
                        0.5 * (decoded.frames[1][std::size_t(i)][a] + decoded.frames[2][std::size_t(i)][a]), 1e-5);

    // The same points from a float64 file, written to an (N, 3) float32 file.
    write_points_f8(test_tmp("sample_points.npy"), flat);
    ASSERT_EQ(0, run_cli("sample " + asset + " --t 1 --points-file " + test_tmp("sample_points.npy") + " --out " +
                             test_tmp("sample_v.npy"),
                         &log))
        << log;
    EXPECT_NE(log.find("32 velocities at t = 1"), std::string::npos) << log;
    std::string shape;
    const std::vector<float> v = read_vectors_f4(test_tmp("sample_v.npy"), &shape);
    EXPECT_EQ(shape, "(32, 3)");
    ASSERT_EQ(v.size(), 96u);
    for (std::size_t i = 0; i < 32; ++i)
        for (int a = 0; a < 3; ++a) EXPECT_EQ(v[i * 3 + std::size_t(a)], decoded.frames[1][i][a]) << "point " << i;

    // Outside the box: clamp gives the nearest voxel centre's value, zero gives 0.
    ASSERT_EQ(0, run_cli_split("sample " + asset + " --t 1 --points \"0.25,0.25,-5\" --border zero", &out, &err)) << err;
    EXPECT_EQ(out, "0.25 0.25 -5 0 0 0\n");
    ASSERT_EQ(0, run_cli_split("sample " + asset + " --t 1 --points \"0.25,0.25,-5\"", &out, &err)) << err;
    rows = parse_sample_lines(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_FLOAT_EQ(float(rows[0][3]), decoded.frames[1][0].x);
}

TEST(CliSample, ErrorsNameThePointOrFile) {
    const std::string input = write_ramp("sample_err_in.npy"), asset = test_tmp("sample_err.lfld");
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + asset + " --loop 3 --schedule simple --codec raw", &log)) << log;
    EXPECT_EQ(2, run_cli("sample " + asset + " --t 0 --points \"1,2,3 4,5\"", &log));
    EXPECT_NE(log.find("--points: point '4,5' is not x,y,z"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("sample " + asset + " --t 0 --points \"1,2,x\"", &log));
    EXPECT_NE(log.find("point '1,2,x'"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("sample " + asset + " --points \"1,2,3\"", &log));  // no --t
    EXPECT_EQ(2, run_cli("sample " + asset + " --t 0", &log));
    EXPECT_NE(log.find("give --points"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("sample " + asset + " --t 0 --points \"1,2,3\" --out " + test_tmp("v.exr"), &log));
    EXPECT_NE(log.find("must end in .npy"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("sample " + asset + " --t 0 --points \"1,2,3\" --border wrap", &log));
    EXPECT_EQ(1, run_cli("sample " + test_tmp("no_such.lfld") + " --t 0 --points \"1,2,3\"", &log));
    EXPECT_NE(log.find("no_such.lfld"), std::string::npos) << log;
    EXPECT_EQ(1, run_cli("sample " + asset + " --t 0 --points-file " + test_tmp("no_such_points.npy"), &log));
    EXPECT_NE(log.find("no_such_points.npy: cannot open"), std::string::npos) << log;
    write_points_f8(test_tmp("sample_pairs.npy"), {1, 2, 3, 4, 5, 6, 7, 8}, 2);
    EXPECT_EQ(1, run_cli("sample " + asset + " --t 0 --points-file " + test_tmp("sample_pairs.npy"), &log));
    EXPECT_NE(log.find("sample_pairs.npy: array shape (4, 2) is not (N, 3)"), std::string::npos) << log;
    EXPECT_EQ(1, run_cli("sample " + asset + " --t 0 --points-file " + input, &log));  // frames, not points
    EXPECT_NE(log.find("array shape (12, 8, 2, 2, 3) is not (N, 3)"), std::string::npos) << log;
}

TEST(CliDryRun, ReportsThePlanAndWritesNothing) {
    const std::string input = write_column("dry_in.npy"), out = test_tmp("dry_out.lfld");
    std::filesystem::remove(out);
    const std::string bake = "bake " + input + " --loop 4 --blocks 5 --block-size 4 --flowline \"5.5,3.5,0.5 5.5,3.5,15.5\"";
    std::string stdout_text, stderr_text;
    ASSERT_EQ(0, run_cli_split(bake + " --out " + out + " --dry-run --json", &stdout_text, &stderr_text)) << stderr_text;
    EXPECT_FALSE(std::filesystem::exists(out));
    for (const auto& e : std::filesystem::directory_iterator(LOOPFIELD_TEST_TMP))
        EXPECT_EQ(e.path().filename().string().find("dry_out"), std::string::npos) << e.path();
    const json j = json::parse(stdout_text);  // stdout holds the JSON alone

    // The schema of docs/cli.md.
    for (const char* key : {"input", "output", "choices", "plan", "coverage", "memory", "time", "warnings"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["input"]["frames"], 12);
    EXPECT_EQ(j["input"]["dims"], json({12, 8, 16}));
    EXPECT_EQ(j["output"]["path"], out);
    EXPECT_EQ(j["output"]["codec"], "pred");
    const json& plan = j["plan"];
    EXPECT_EQ(plan["schedule"], "staggered");
    EXPECT_EQ(plan["loop"], 4);
    EXPECT_EQ(plan["block_count"], 5);
    EXPECT_EQ(plan["block_size"], 4);
    ASSERT_EQ(plan["blocks"].size(), 5u);
    for (const json& b : plan["blocks"])
        for (const char* key : {"center", "begin", "end", "phase"}) EXPECT_TRUE(b.contains(key)) << key;
    EXPECT_EQ(plan["frames_available"], 12);
    EXPECT_EQ(plan["frames_read"]["first"], 0);
    EXPECT_EQ(plan["frames_read"]["last"].get<int>(), plan["frames_needed"].get<int>() - 1);
    const json& c = j["coverage"];
    EXPECT_EQ(c["voxels"], 12 * 8 * 16);
    EXPECT_EQ(c["covered_voxels"].get<long>() + c["uncovered_voxels"].get<long>(), 12 * 8 * 16);
    EXPECT_EQ(c["edge_blocks"], 0);
    EXPECT_GT(c["energy_covered"].get<double>(), 0.99);  // the column lies inside the blocks
    EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
    EXPECT_GT(j["memory"]["total_bytes"].get<long>(), 0);
    EXPECT_EQ(j["memory"]["frame_bytes"], 12 * 8 * 16 * 12);
    EXPECT_GE(j["memory"]["peak_input_frames"].get<int>(), 1);
    EXPECT_EQ(j["memory"]["encoder_bytes"], 4 * 12 * 8 * 16 * 12);  // K = 4 frames of the group of 8
    EXPECT_GE(j["time"]["total_seconds"].get<double>(), 0.0);
    EXPECT_FALSE(j["time"]["basis"].get<std::string>().empty());

    // A real bake of the same plan: the frames it needs and the voxels it leaves uncovered.
    std::string log;
    ASSERT_EQ(0, run_cli(bake + " --out " + out, &log)) << log;
    EXPECT_NE(log.find("needs " + std::to_string(plan["frames_needed"].get<int>()) + " input frames"), std::string::npos)
        << log;
    ASSERT_EQ(0, run_cli_split("info " + out + " --json", &stdout_text, &stderr_text)) << stderr_text;
    const json info = json::parse(stdout_text);
    EXPECT_EQ(info["provenance"]["uncovered_voxels"], c["uncovered_voxels"]);
    EXPECT_EQ(info["provenance"]["schedule"]["required_frames"], plan["frames_needed"]) << info["provenance"];

    // The text report.
    ASSERT_EQ(0, run_cli(bake + " --dry-run", &log)) << log;
    EXPECT_NE(log.find("frames  needs " + std::to_string(plan["frames_needed"].get<int>()) + " of the 12 input frames"),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("dry run: nothing written"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli(bake + " --json --out " + test_tmp("dry_x.npy"), &log));
    EXPECT_NE(log.find("--json applies to --dry-run"), std::string::npos) << log;
    // Too few input frames: the plan is printed, then refused.
    EXPECT_EQ(1, run_cli("bake " + input + " --loop 4 --blocks 12 --block-size 4 --flowline \"5.5,3.5,0.5 5.5,3.5,15.5\""
                         " --dry-run --seam-blend 0 --step 1",
                         &log));
    EXPECT_NE(log.find("the plan needs 15 input frames"), std::string::npos) << log;
}

TEST(CliDryRun, WarnsWhenTheFlowLineSitsInACorner) {
    const std::string input = write_column("dry_corner_in.npy");
    // The line runs up the grid's corner edge (world x = y = 0): every block is half outside, far from the column.
    const std::string bake = "bake " + input + " --loop 4 --blocks 5 --block-size 4 --flowline \"0,0,0 0,0,16\"";
    std::string out, err;
    ASSERT_EQ(0, run_cli_split(bake + " --dry-run --json", &out, &err)) << err;
    const json j = json::parse(out);
    EXPECT_LT(j["coverage"]["energy_covered"].get<double>(), 0.5);
    EXPECT_EQ(j["coverage"]["edge_blocks"], 5);
    ASSERT_EQ(j["warnings"].size(), 2u) << j["warnings"];
    EXPECT_NE(err.find("loopfield: warning: the blocks cover 0 % of the flow's kinetic energy"), std::string::npos) << err;
    EXPECT_NE(err.find("loopfield: warning: 5 of 5 blocks have their centre outside the grid's voxel centres"),
              std::string::npos)
        << err;
    // A real bake warns the same way, and still bakes.
    ASSERT_EQ(0, run_cli_split(bake + " --out " + test_tmp("dry_corner.npy"), &out, &err)) << err;
    EXPECT_NE(err.find("loopfield: warning: the blocks cover 0 %"), std::string::npos) << err;
    EXPECT_NE(out.find("cover   5 blocks cover 0 % of the flow's kinetic energy"), std::string::npos) << out;
    EXPECT_TRUE(std::filesystem::exists(test_tmp("dry_corner.npy")));
}

TEST(CliQuiet, SilencesProgressLines) {
    const std::string input = write_ramp("quiet_in.npy");
    const std::string bake = "bake " + input + " --loop 3 --schedule simple --out " + test_tmp("quiet.lfld");
    std::string out, err;
    // Off a terminal, progress is one plain line per stage when it ends.
    ASSERT_EQ(0, run_cli_split(bake, &out, &err)) << err;
    EXPECT_NE(err.find("3/3, in "), std::string::npos) << err;
    ASSERT_EQ(0, run_cli_split(bake + " --quiet", &out, &err)) << err;
    EXPECT_EQ(err, "");
    EXPECT_NE(out.find("wrote   "), std::string::npos) << out;  // results still print
    ASSERT_EQ(0, run_cli_split("decode " + test_tmp("quiet.lfld") + " --out " + test_tmp("quiet.npy"), &out, &err)) << err;
    EXPECT_NE(err.find("decode     3/3, in "), std::string::npos) << err;
    ASSERT_EQ(0, run_cli_split("decode " + test_tmp("quiet.lfld") + " --out " + test_tmp("quiet.npy") + " -q", &out, &err))
        << err;
    EXPECT_EQ(err, "");
    ASSERT_EQ(0, run_cli_split("export " + test_tmp("quiet.lfld") + " --format vf --out " + test_tmp("quiet_vf") + " --quiet",
                               &out, &err))
        << err;
    EXPECT_EQ(err, "");
}
