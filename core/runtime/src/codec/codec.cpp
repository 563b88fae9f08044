#include "loopfield/codec.hpp"

#include <cmath>
#include <sstream>

#include "loopfield/error.hpp"

namespace loopfield {

namespace {
struct CodecName {
    Codec codec;
    const char* name;
};
constexpr CodecName codec_names[] = {
    {Codec::raw, "raw"},     {Codec::half, "half"},   {Codec::quant8, "quant8"}, {Codec::quant16, "quant16"},
    {Codec::zfp3d, "zfp3d"}, {Codec::zfp4d, "zfp4d"}, {Codec::pred, "pred"},
};
}  // namespace

const char* codec_name(Codec codec) {
    for (const CodecName& c : codec_names)
        if (c.codec == codec) return c.name;
    throw Error("codec: unknown codec value " + std::to_string(int(codec)));
}

Codec parse_codec(const std::string& name) {
    for (const CodecName& c : codec_names)
        if (name == c.name) return c.codec;
    if (name == "zfp") return Codec::zfp4d;
    std::string valid;
    for (const CodecName& c : codec_names) valid += std::string(valid.empty() ? "" : ", ") + c.name;
    throw Error("codec: unknown codec '" + name + "'; valid codecs: " + valid);
}

std::vector<Codec> all_codecs() {
    std::vector<Codec> codecs;
    for (const CodecName& c : codec_names) codecs.push_back(c.codec);
    return codecs;
}

bool codec_is_lossy(Codec codec) {
    switch (codec) {
        case Codec::raw:
        case Codec::half: return false;
        case Codec::quant8:
        case Codec::quant16:
        case Codec::zfp3d:
        case Codec::zfp4d:
        case Codec::pred: return true;
    }
    throw Error("codec: unknown codec value " + std::to_string(int(codec)));
}

void EncodeOptions::validate() const {
    const char* name = codec_name(codec);  // throws on an unknown value
    if (codec_is_lossy(codec) && !(std::isfinite(tolerance) && tolerance > 0.0 && tolerance < 1.0)) {
        std::ostringstream s;
        s << "encode options: tolerance is " << tolerance << "; codec " << name
          << " needs a relative error bound in (0, 1), e.g. 0.01 for 1 %";
        throw Error(s.str());
    }
    if (codec_is_lossy(codec) && tolerance < 1e-7)
        throw Error("encode options: tolerance " + std::to_string(tolerance) +
                    " is below float32 precision (1e-7); use codec raw");
    if (brick < 4 || brick > 64 || (brick & (brick - 1)) != 0)
        throw Error("encode options: brick is " + std::to_string(brick) + ", must be a power of two in [4, 64]");
    if (frames_per_group < 1 || frames_per_group > 64)
        throw Error("encode options: frames_per_group is " + std::to_string(frames_per_group) +
                    ", must be in [1, 64]");
    if (threads < 0 || threads > 1024)
        throw Error("encode options: threads is " + std::to_string(threads) + ", must be in [0, 1024] (0 = all cores)");
    if (zstd_level < 1 || zstd_level > 19)
        throw Error("encode options: zstd_level is " + std::to_string(zstd_level) + ", must be in [1, 19]");
}

}  // namespace loopfield
