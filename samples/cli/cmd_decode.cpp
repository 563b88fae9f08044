// `loopfield decode LOOP.lfld --out loop.npy`: an asset back to dense frames, one frame in memory.
#include <cstdio>
#include <functional>
#include <memory>

#include "commands.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/io/npy.hpp"
#include "open_asset.hpp"
#include "option_checks.hpp"

namespace loopfield::cli {
namespace {

struct DecodeArgs {
    std::string path;
    std::string out;
    int threads = 0;
};

void run_decode(const DecodeArgs& a) {
    if (io::lower_extension(a.out) != "npy")
        throw UsageError("decode: --out " + a.out + " must end in .npy (export writes the other formats)");
    const std::shared_ptr<const Field> f = open_asset("decode", a.path);
    // Frame by frame into the file: memory is one frame, whatever K.
    Progress progress("decode");
    io::write_npy_frames(a.out, f->grid(), f->frame_count(), [&](const std::function<void(const Frame&)>& add) {
        Frame frame(f->grid().voxel_count());
        FramePlayer player(f, a.threads);  // in order: each frame decodes little more than itself
        for (int k = 0; k < f->frame_count(); ++k) {
            player.decode_frame(k, &frame[0].x);
            add(frame);
            progress.update(k + 1, f->frame_count());
        }
    });
    std::printf("wrote   %s (%d frames, %s)\n", a.out.c_str(), f->frame_count(), describe(f->grid()).c_str());
}

void add_decode_command(CLI::App& app) {
    auto args = std::make_shared<DecodeArgs>();
    CLI::App* cmd = app.add_subcommand("decode", "Decode a .lfld asset back to dense frames (.npy)");
    cmd->footer("Example:\n  loopfield decode loop.lfld --out loop.npy --threads 4");
    cmd->add_option("LOOP", args->path, "The asset (.lfld)")->required();
    cmd->add_option("--out", args->out, "Output .npy, shape (K, nz, ny, nx, 3) float32")->required();
    add_threads_option(*cmd, args->threads, "Decoding threads");
    add_quiet_flag(*cmd);
    cmd->callback([args] { run_decode(*args); });
}

const CommandRegistrar decode_registrar{"decode", add_decode_command};

}  // namespace
}  // namespace loopfield::cli
