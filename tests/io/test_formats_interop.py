"""loopfield's file formats checked against implementations loopfield did not write.

OpenEXR's official Python bindings (pip: openexr) read the EXR atlases loopfield
writes and write plain atlases loopfield reads; pygltflib writes a flow line
loopfield reads and reads the debug scene loopfield writes; numpy reads .vf and
.fga by their documented byte layouts.

Run:  pip install -r scripts/requirements-test.txt   (openexr, pygltflib, numpy, pytest: all required)
      LOOPFIELD_CLI=build/samples/cli/loopfield python -m pytest tests/io/test_formats_interop.py
(LOOPFIELD_CLI defaults to build/samples/cli/loopfield under the repository.)
"""
import os
import pathlib
import struct
import subprocess

# Plain imports: scripts/requirements-test.txt installs these, so a missing one is a broken set-up
# and must fail the run, not skip it.
import numpy as np
import OpenEXR
import pygltflib
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = pathlib.Path(os.environ.get("LOOPFIELD_CLI", ROOT / "build" / "samples" / "cli" / "loopfield"))


@pytest.fixture(autouse=True)
def cli_is_built():
    """Every test here drives the CLI: without it each one fails (none is skipped)."""
    if not CLI.is_file():
        pytest.fail(f"loopfield CLI not found at {CLI}; build it or set LOOPFIELD_CLI")


def run(*args):
    done = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, f"loopfield {' '.join(map(str, args))} failed:\n{done.stdout}\n{done.stderr}"
    return done


def run_failing(*args):
    done = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True)
    assert done.returncode != 0
    return done.stderr


def frames(count, nx, ny, nz, seed=1):
    """(frames, nz, ny, nx, 3) float32, distinct values everywhere."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-4.0, 4.0, size=(count, nz, ny, nx, 3)).astype(np.float32)


def atlas_of(frame, tiles_x):
    """The documented atlas: slice z at tile (z % tiles_x, z // tiles_x), row-major from the top-left."""
    nz, ny, nx, _ = frame.shape
    tiles_y = -(-nz // tiles_x)
    atlas = np.zeros((ny * tiles_y, nx * tiles_x, 3), np.float32)
    for z in range(nz):
        tx, ty = z % tiles_x, z // tiles_x
        atlas[ty * ny:(ty + 1) * ny, tx * nx:(tx + 1) * nx] = frame[z]
    return atlas


def test_openexr_reads_loopfield_atlases(tmp_path):
    data = frames(3, 5, 4, 7)
    np.save(tmp_path / "in.npy", data)
    for pixel, dtype in (("float", np.float32), ("half", np.float16)):
        out = tmp_path / pixel
        run("export", tmp_path / "in.npy", "--format", "exr", "--out", out, "--exr-pixel", pixel,
            "--voxel-size", 0.25, "--origin", "1,2,3", "--fps", 30)
        for k in range(3):
            with OpenEXR.File(str(out / f"frame.{k:04d}.exr"), separate_channels=True) as f:
                header, channels = f.header(), f.channels()
                assert sorted(channels) == ["B", "G", "R"]
                assert tuple(np.asarray(header["loopfield.dims"]).tolist()) == (5, 4, 7)
                assert tuple(np.asarray(header["loopfield.origin"]).tolist()) == (1.0, 2.0, 3.0)
                assert header["loopfield.voxelSize"] == 0.25
                assert header["loopfield.fps"] == 30.0
                tiles_x = header["loopfield.tilesX"]
                assert tiles_x == 3  # ceil(sqrt(7))
                assert "loopfield.loopLength" not in header  # an input sequence, not a baked loop
                want = atlas_of(data[k], tiles_x).astype(dtype)
                for c, name in enumerate("RGB"):
                    assert channels[name].pixels.dtype == dtype
                    np.testing.assert_array_equal(channels[name].pixels, want[:, :, c])


def write_plain_atlas(path, atlas, dtype):
    header = {"compression": OpenEXR.PIZ_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGB": atlas.astype(dtype)}) as f:
        f.write(str(path))


def test_loopfield_reads_openexr_plain_atlases(tmp_path):
    data = frames(2, 6, 3, 5, seed=2)
    for dtype in (np.float32, np.float16):
        name = np.dtype(dtype).name
        for k in range(2):
            write_plain_atlas(tmp_path / f"{name}.{k + 10:04d}.exr", atlas_of(data[k], 2), dtype)
        run("export", tmp_path / f"{name}.####.exr", "--tiles-x", 2, "--slices", 5, "--voxel-size", 0.5,
            "--format", "npy", "--out", tmp_path / f"out_{name}")
        back = np.load(tmp_path / f"out_{name}" / "frame.npy")
        assert back.shape == data.shape
        np.testing.assert_array_equal(back, data.astype(dtype).astype(np.float32))
    # Without the stated grid a plain atlas is refused, naming the file.
    err = run_failing("export", tmp_path / "float32.0010.exr", "--format", "npy", "--out", tmp_path / "x")
    assert "float32.0010.exr" in err and "--tiles-x" in err
    # Tiles that do not divide the atlas are refused.
    err = run_failing("export", tmp_path / "float32.0010.exr", "--tiles-x", 5, "--slices", 5,
                      "--format", "npy", "--out", tmp_path / "x")
    assert "does not divide" in err


def test_exr_round_trip_through_the_cli_is_exact(tmp_path):
    data = frames(2, 4, 4, 9, seed=3)
    np.save(tmp_path / "in.npy", data)
    run("export", tmp_path / "in.npy", "--format", "exr", "--out", tmp_path / "exr", "--atlas-tiles-x", 4)
    run("export", tmp_path / "exr", "--format", "npy", "--out", tmp_path / "back")
    np.testing.assert_array_equal(np.load(tmp_path / "back" / "frame.npy"), data)


def gltf_positions(gltf, accessor_index):
    acc = gltf.accessors[accessor_index]
    view = gltf.bufferViews[acc.bufferView]
    blob = gltf.binary_blob() if gltf.buffers[0].uri is None else gltf.get_data_from_buffer_uri(gltf.buffers[0].uri)
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    return np.frombuffer(blob, np.float32, acc.count * 3, start).reshape(-1, 3)


def write_pygltflib_line(path, points, translation, scale, name):
    blob = np.asarray(points, np.float32).tobytes()
    g = pygltflib.GLTF2(
        scene=0,
        scenes=[pygltflib.Scene(nodes=[0, 1])],
        nodes=[pygltflib.Node(name=name, mesh=0, translation=translation, scale=scale),
               pygltflib.Node(name="decoy", mesh=1)],
        meshes=[pygltflib.Mesh(name="curve", primitives=[pygltflib.Primitive(
                    attributes=pygltflib.Attributes(POSITION=0), mode=pygltflib.LINE_STRIP)]),
                pygltflib.Mesh(name="other", primitives=[pygltflib.Primitive(
                    attributes=pygltflib.Attributes(POSITION=0), mode=pygltflib.LINE_STRIP)])],
        accessors=[pygltflib.Accessor(bufferView=0, componentType=pygltflib.FLOAT, count=len(points),
                                      type=pygltflib.VEC3, min=np.min(points, 0).tolist(), max=np.max(points, 0).tolist())],
        bufferViews=[pygltflib.BufferView(buffer=0, byteOffset=0, byteLength=len(blob), target=pygltflib.ARRAY_BUFFER)],
        buffers=[pygltflib.Buffer(byteLength=len(blob))],
    )
    g.set_binary_blob(blob)
    if str(path).endswith(".gltf"):
        g.convert_buffers(pygltflib.BufferFormat.DATAURI)
    g.save(str(path))


@pytest.mark.parametrize("ext", ["glb", "gltf"])
def test_gltf_line_from_pygltflib_and_debug_scene_read_by_pygltflib(tmp_path, ext):
    nx, ny, nz, h = 10, 10, 20, 0.1
    data = np.zeros((1, nz, ny, nx, 3), np.float32)
    data[..., 2] = 1.0  # uniform upward flow
    np.save(tmp_path / "in.npy", data)
    local = [[0.0, 0.0, 0.0], [0.05, 0.0, 0.3], [0.0, 0.05, 0.7]]
    write_pygltflib_line(tmp_path / f"line.{ext}", local, [0.5, 0.5, 0.2], [1.0, 1.0, 2.0], "spine")
    # Two lines in the file: without a name the reader refuses and lists them.
    err = run_failing("export", tmp_path / "in.npy", "--voxel-size", h, "--format", "gltf", "--out", tmp_path,
                      "--flowline-file", tmp_path / f"line.{ext}")
    assert "several lines" in err and "'spine'" in err and "'decoy'" in err
    run("export", tmp_path / "in.npy", "--voxel-size", h, "--format", "gltf", "--out", tmp_path / "scene",
        "--flowline-file", tmp_path / f"line.{ext}", "--flowline-node", "spine", "--blocks", 3, "--block-size", 4,
        "--streamlines", 3, "--glb")
    scene = pygltflib.GLTF2().load(str(tmp_path / "scene" / "frame.glb"))
    nodes = {n.name: n for n in scene.nodes}
    assert {"domain", "flowline", "blocks", "streamlines", "block 0", "block 1", "block 2"} <= set(nodes)
    world = np.asarray(local) * [1.0, 1.0, 2.0] + [0.5, 0.5, 0.2]
    line_mesh = scene.meshes[nodes["flowline"].mesh]
    assert line_mesh.primitives[0].mode == pygltflib.LINE_STRIP
    np.testing.assert_allclose(gltf_positions(scene, line_mesh.primitives[0].attributes.POSITION), world, atol=1e-6)
    domain = gltf_positions(scene, scene.meshes[nodes["domain"].mesh].primitives[0].attributes.POSITION)
    np.testing.assert_allclose(domain.min(0), [0, 0, 0], atol=1e-6)
    np.testing.assert_allclose(domain.max(0), [1.0, 1.0, 2.0], atol=1e-6)
    # Streamlines of a uniform upward field are vertical lines that reach the top of the domain.
    streams = [nodes[f"streamline {i}"] for i in range(3) if f"streamline {i}" in nodes]
    assert len(streams) == 3
    for s in streams:
        p = gltf_positions(scene, scene.meshes[s.mesh].primitives[0].attributes.POSITION)
        np.testing.assert_allclose(p[:, :2], np.broadcast_to(p[0, :2], p[:, :2].shape), atol=1e-5)
        assert p[0, 2] < 0.06 and p[-1, 2] > 1.94


def test_vf_and_fga_match_their_documented_layouts(tmp_path):
    data = frames(2, 3, 4, 5, seed=4)
    np.save(tmp_path / "in.npy", data)
    run("export", tmp_path / "in.npy", "--format", "vf", "--out", tmp_path / "vf")
    raw = (tmp_path / "vf" / "frame.0001.vf").read_bytes()
    assert raw[:4] == b"VF_V" and struct.unpack("<3H", raw[4:10]) == (3, 4, 5)
    assert len(raw) == 10 + 12 * 3 * 4 * 5
    np.testing.assert_array_equal(np.frombuffer(raw, "<f4", offset=10).reshape(5, 4, 3, 3), data[1])

    run("export", tmp_path / "in.npy", "--format", "fga", "--out", tmp_path / "fga", "--voxel-size", 2,
        "--origin", "-3,0,1")
    values = [v for v in (tmp_path / "fga" / "frame.0000.fga").read_text().replace("\n", ",").split(",") if v.strip()]
    assert [int(v) for v in values[:3]] == [3, 4, 5]
    assert [float(v) for v in values[3:9]] == [-3, 0, 1, 3, 8, 11]
    np.testing.assert_array_equal(np.asarray(values[9:], np.float32).reshape(5, 4, 3, 3), data[0])
    # Read back through loopfield: the same frames.
    run("export", tmp_path / "fga", "--format", "npy", "--out", tmp_path / "back")
    np.testing.assert_array_equal(np.load(tmp_path / "back" / "frame.npy"), data)


def test_fga_warns_over_unreal_limit_and_resample_fits(tmp_path):
    data = np.ones((1, 4, 4, 130, 3), np.float32)
    np.save(tmp_path / "wide.npy", data)
    done = run("export", tmp_path / "wide.npy", "--format", "fga", "--out", tmp_path / "a")
    assert "128" in done.stderr and "--resample" in done.stderr
    done = run("export", tmp_path / "wide.npy", "--format", "fga", "--out", tmp_path / "b", "--resample", "128,4,4")
    assert "warning" not in done.stderr
    values = (tmp_path / "b" / "frame.0000.fga").read_text().split(",")
    assert [int(v) for v in values[:3]] == [128, 4, 4]
    # The box is kept: non-cubic voxels are fine in .fga, refused for EXR.
    assert [float(v) for v in values[3:9]] == [0, 0, 0, 130, 4, 4]
    err = run_failing("export", tmp_path / "wide.npy", "--format", "exr", "--out", tmp_path / "c", "--resample", "128,4,4")
    assert "not cubes" in err


def test_openexr_reads_a_baked_loop_with_its_loop_attributes(tmp_path):
    data = frames(8, 6, 6, 12, seed=5)
    np.save(tmp_path / "in.npy", data)
    run("bake", tmp_path / "in.npy", "--voxel-size", 0.5, "--out", tmp_path / "loop.lfld", "--loop", 4,
        "--blocks", 3, "--block-size", 2, "--flowline", "1.5,1.5,0.5 1.5,1.5,5.5", "--codec", "raw")
    run("export", tmp_path / "loop.lfld", "--format", "exr", "--exr-pixel", "half", "--exr-compression", "zip",
        "--out", tmp_path / "exr")
    run("export", tmp_path / "loop.lfld", "--format", "npy", "--out", tmp_path / "npy")
    loop = np.load(tmp_path / "npy" / "loop.npy")
    assert loop.shape == (4, 12, 6, 6, 3)
    for k in range(4):
        with OpenEXR.File(str(tmp_path / "exr" / f"loop.{k:04d}.exr"), separate_channels=True) as f:
            header, channels = f.header(), f.channels()
            assert header["loopfield.loopLength"] == 4 and header["loopfield.loopFrame"] == k
            assert header["compression"] == OpenEXR.ZIP_COMPRESSION
            want = atlas_of(loop[k], header["loopfield.tilesX"]).astype(np.float16)
            for c, name in enumerate("RGB"):
                np.testing.assert_array_equal(channels[name].pixels, want[:, :, c])
    assert not (tmp_path / "exr" / "loop.0004.exr").exists()
