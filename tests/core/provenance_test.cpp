#include <nlohmann/json.hpp>

#include "loopfield/provenance.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {

Sequence still_sequence(glm::ivec3 dims, int frames) {
    Sequence s;
    s.grid.dims = dims;
    s.grid.voxel_size = 0.5;
    s.fps = 30.0;
    s.frames.assign(std::size_t(frames), Frame(s.grid.voxel_count(), glm::vec3(0, 0, 1)));
    return s;
}

}  // namespace

TEST(Provenance, RoundTripsWhatTheBakeRecords) {
    const Sequence in = still_sequence({4, 4, 8}, 20);
    SequenceSource source(in);
    BakeOptions o;
    o.schedule.loop = 6;
    o.blocks = 3;
    o.block_size = 2;
    o.flowline.points = {{1, 1, 0.25}, {1, 1, 3.75}};
    const BakePlan plan(in.grid, o, in.frame_count());
    const Provenance p = provenance_of(plan, source, "fire.npy");
    const std::string json = to_json(p);
    const Provenance q = parse_provenance(json, "a.lfld");
    EXPECT_EQ(to_json(q), json);
    EXPECT_EQ(q.input_name, "fire.npy");
    EXPECT_EQ(q.input_frames, 20);
    EXPECT_EQ(q.input_fps, 30.0);
    EXPECT_EQ(q.input_grid, in.grid);
    EXPECT_EQ(q.schedule, "staggered");
    EXPECT_EQ(q.loop, 6);
    EXPECT_EQ(q.required_frames, plan.required_frames());
    EXPECT_TRUE(q.staggered());
    ASSERT_EQ(q.blocks.size(), 3u);
    EXPECT_EQ(q.blocks[2].begin, plan.blocks()[2].begin);
    EXPECT_EQ(q.blocks[2].end, plan.blocks()[2].end);
    EXPECT_EQ(q.phases[2], plan.schedule().phase(2));
    EXPECT_EQ(q.seam_blend, 4);  // 2K/3, resolved
    EXPECT_EQ(q.fill, "blend");
    // The keys, as documented (scripts read them).
    const auto j = nlohmann::json::parse(json);
    for (const char* key : {"tool", "input", "schedule", "flowline", "block_count", "block_size", "blocks", "phase",
                            "placement", "overlap", "fill", "seam_blend", "keep_variance", "uncovered_voxels"})
        EXPECT_TRUE(j.contains(key)) << key;

    BakeOptions simple;
    simple.schedule.kind = ScheduleKind::simple;
    simple.schedule.loop = 6;
    const Provenance s = parse_provenance(to_json(provenance_of(BakePlan(in.grid, simple, 20), source)), "b.lfld");
    EXPECT_FALSE(s.staggered());
    EXPECT_EQ(s.schedule, "simple");
    EXPECT_EQ(s.projection, "");
    EXPECT_FALSE(nlohmann::json::parse(json).contains("projection"));

    // A projected bake records its faces.
    simple.project = true;
    simple.projection.faces[Face::z_max] = FaceFlow::open;
    const Provenance projected = parse_provenance(to_json(provenance_of(BakePlan(in.grid, simple, 20), source)), "c.lfld");
    EXPECT_EQ(projected.projection, "-x keep, +x keep, -y keep, +y keep, -z keep, +z open");
}

TEST(Provenance, OtherToolsKeysAreIgnoredWrongTypesNamed) {
    EXPECT_EQ(parse_provenance(R"({"made_by": "houdini", "frames": [1, 2]})", "x.lfld").tool, "");
    EXPECT_ERROR_WITH(parse_provenance("[1]", "x.lfld"), "x.lfld: provenance is not a JSON object");
    EXPECT_ERROR_WITH(parse_provenance(R"({"tool": 3})", "x.lfld"), "x.lfld: provenance tool is not a string: 3");
    EXPECT_ERROR_WITH(parse_provenance(R"({"schedule": {"loop": 2.5}})", "x.lfld"),
                      "provenance loop is not an integer: 2.5");
    EXPECT_ERROR_WITH(parse_provenance(R"({"flowline": [[0, 0, 0], [0, 0, 1]]})", "x.lfld"),
                      "provenance block_count is missing");
}
