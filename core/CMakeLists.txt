# core/runtime (loopfield::runtime): what a game ships. The .lfld asset, its codecs, the Field and
# its Sampler; zstd, zfp and zlib only.
# core/bake (loopfield::bake): what makes an asset. Grid sources to loops: flow line, blocks,
# schedule, bake, projection, metrics, the choices a bake makes, provenance and the encoder.
# core/flame (loopfield::flame): what a loop looks like. A flame carried by velocity frames, rendered,
# and the measures of what the eye sees.
add_subdirectory(runtime)
add_subdirectory(bake)
add_subdirectory(flame)
