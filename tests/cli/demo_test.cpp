// `loopfield demo` on a small grid, end to end: files, cache, and the metrics that make the point.
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "loopfield/io/npy.hpp"
#include "test_util.hpp"

namespace {
nlohmann::json read_json(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}
}  // namespace

TEST(Demo, SmallPlumeStaggeredLoopIsFarSmootherThanSimple) {
    const std::string dir = test_tmp("demo-small");
    std::filesystem::remove_all(dir);
    const std::string args = "demo --size 16,16,32 --frames 80 --loop 12 --blocks 10 --seed 3 --out " + dir;
    std::string log;
    ASSERT_EQ(0, run_cli(args, &log)) << log;

    for (const char* f : {"input.npy", "simple.npy", "crossfade.npy", "staggered.npy", "simple.lfld", "crossfade.lfld",
                          "staggered.lfld", "jumps.png", "metrics.json", "slice.png", "loop.gif", "particles.gif",
                          "simple-loop.gif", "flame.gif", "flame-strip.png", "simple-flame.gif", "simple-flame-strip.png",
                          "flames.png", "flame-jerk.png"})
        EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f << "\n" << log;
    std::ifstream png(dir + "/jumps.png", std::ios::binary);
    char sig[8] = {};
    png.read(sig, 8);
    EXPECT_EQ(std::string(sig, 8), "\x89PNG\r\n\x1a\n");
    EXPECT_NE(log.find("loopfield bake frames.npy"), std::string::npos) << log;

    const loopfield::Sequence input = loopfield::io::read_npy(dir + "/input.npy");
    EXPECT_EQ(input.frame_count(), 10 + 12 - 1);  // the staggered loop's n + K - 1 frames
    EXPECT_EQ(loopfield::io::read_npy(dir + "/staggered.npy").frame_count(), 12);

    const nlohmann::json m = read_json(dir + "/metrics.json");
    const double simple = m["loops"]["simple"]["seam_ratio"], staggered = m["loops"]["staggered"]["seam_ratio"];
    // Measured on 16 x 16 x 32 plumes, seeds 1-5: simple / staggered seam ratio 2.9-3.5, staggered 1.17-1.36.
    EXPECT_GT(simple, 2.0 * staggered) << "simple " << simple << ", staggered " << staggered;
    EXPECT_LT(staggered, 1.8);
    // The simple loop's seam is its wrap step K-1 -> 0.
    EXPECT_EQ(m["loops"]["simple"]["worst_step"], 11);
    // Crossfading hides the seam by blending, and loses more of the turbulence than staggering
    // (measured: staggered keeps 0.65-0.81 of the fluctuation energy, crossfade 0.56-0.63).
    EXPECT_GT(m["loops"]["staggered"]["fluctuation_retention"].get<double>(),
              m["loops"]["crossfade"]["fluctuation_retention"].get<double>());

    // The flame each loop drives, measured against the flame the input drives.
    for (const char* loop : {"simple", "crossfade", "paper", "staggered"}) {
        const nlohmann::json& f = m["loops"][loop]["flame"];
        for (const char* key : {"flame_jerk_prominence", "flame_seam_jerk", "flame_brightness_drift", "flame_height_drift"})
            EXPECT_GT(f[key].get<double>(), 0.0) << loop << " " << key << " " << f;
        EXPECT_LE(f["flame_seam_jerk"].get<double>(), f["flame_jerk_prominence"].get<double>()) << loop;
    }
    EXPECT_EQ(m["input_flame"]["flame_jerk_median"], 1.0);
    // The simple loop's flame kinks where its velocity jumps: its worst frame is within two of a loop
    // point (recording starts at t = K, so the loop points are recorded frames 0, K, 2K). Measured:
    // frame 11, jerk 1.56 of the input flame's median against 1.17 for the staggered loop and 1.23
    // for the input's own.
    const int worst = m["loops"]["simple"]["flame"]["flame_worst_frame"], phase = worst % 12;
    EXPECT_TRUE(phase <= 2 || phase >= 10) << worst;
    EXPECT_GT(m["loops"]["simple"]["flame"]["flame_seam_jerk"].get<double>(),
              m["loops"]["staggered"]["flame"]["flame_seam_jerk"].get<double>());
    EXPECT_NE(log.find("flame, over input"), std::string::npos) << log;

    // A second run with the same parameters and seed reuses the simulation.
    ASSERT_EQ(0, run_cli(args, &log)) << log;
    EXPECT_NE(log.find("reusing the cached run"), std::string::npos) << log;
    EXPECT_EQ(read_json(dir + "/metrics.json")["loops"], m["loops"]);
}

TEST(Demo, RefusesTooFewFrames) {
    std::string log;
    EXPECT_EQ(1, run_cli("demo --size 16,16,32 --frames 20 --loop 12 --blocks 10 --out " + test_tmp("demo-short"), &log));
    EXPECT_NE(log.find("the loops need 21 frames, the run has 20"), std::string::npos) << log;
}
