# core/runtime (loopfield::runtime): what a game ships. The .lfld asset, its codecs, the Field and
# its Sampler; zstd, zfp and zlib only.
# core/bake (loopfield::bake): what makes an asset. Grid sources to loops: flow line, blocks,
# schedule, bake, projection, metrics, the choices a bake makes, provenance and the encoder.
add_subdirectory(runtime)
add_subdirectory(bake)
