"""The bad inputs of docs/errors.md, one maker per row id: each writes its bad file (or picks its
bad option) in a fresh directory and says how the CLI is run on it, and, where the C ABI or
Python sees the same input, how they are called. test_bad_input.py runs them and compares what
happens with the row.

A maker returns a Case. `cli` is the CLI's argument list (None: no CLI row), run in the case's
directory; `capi` a function returning (lf_result code, lf_last_error text); `python` a function of
the `loopfield` module that should raise the row's exception.
"""
import ctypes
import os
import shutil
import struct
import zlib

import faults_util as u


class Case:
    def __init__(self, cli=None, capi=None, python=None, after=None, preexec=None):
        self.cli, self.capi, self.python, self.after, self.preexec = cli, capi, python, after, preexec


# ---------------------------------------------------------------- the valid files bad ones are made from

class Kit:
    """Valid files, made once: an input .npy, a baked asset of each schedule, and the asset exported
    in every format; the bad inputs are copies of these, cut or changed."""

    def __init__(self, root):
        self.root = root
        os.makedirs(root, exist_ok=True)
        self.npy = u.write_flow_npy(os.path.join(root, "flow.npy"), frames=24, n=8)
        self.asset = os.path.join(root, "loop.lfld")  # crossfade, pred
        self.staggered = os.path.join(root, "stag.lfld")
        self.run(["bake", self.npy, "--out", self.asset, "--loop", "8", "--schedule", "crossfade", "-q"])
        self.run(["bake", self.npy, "--out", self.staggered, "--loop", "8", "--flowline", "4,4,0.5 4,4,7.5",
                  "--blocks", "4", "--block-size", "4", "-q"])
        self.exported = {}
        for fmt in ("exr", "vf", "fga", "vdb"):
            out = os.path.join(root, "export_" + fmt)
            self.run(["export", self.asset, "--format", fmt, "--out", out, "--name", "frame", "-q"])
            self.exported[fmt] = os.path.join(out, "frame.0000." + fmt)
        self.run(["export", self.staggered, "--format", "gltf", "--out", os.path.join(root, "scene"), "-q"])
        self.scene = os.path.join(root, "scene", "stag.gltf")
        self.asset_bytes = u.read_bytes(self.asset)

    def run(self, args):
        r = u.run_cli(args)
        if r.returncode != 0:
            raise RuntimeError("making the test kit: loopfield %s failed (%d): %s" % (" ".join(args), r.returncode, r.stderr))

    def sections(self):
        """(offset, size) of the unit table, provenance and payload, from the asset's header."""
        b = self.asset_bytes
        return [struct.unpack_from("<QQ", b, 136 + 24 * i) for i in range(3)]


def flipped(data, offset, mask=0x5A):
    b = bytearray(data)
    b[offset] ^= mask
    return bytes(b)


def with_header_crc(data):
    """The header's CRC-32 (bytes 252..255) recomputed, so a changed field is met on its own."""
    b = bytearray(data)
    struct.pack_into("<I", b, 252, zlib.crc32(bytes(b[:252])) & 0xFFFFFFFF)
    return bytes(b)


# ---------------------------------------------------------------- how the C ABI and Python are called

def capi_open(path, verify=0):
    def call():
        lib = u.capi()
        f = ctypes.c_void_p()
        o = u.field_options(verify=verify)
        r = lib.lf_field_open(u.lf_ctypes.header_version(), path.encode(), ctypes.byref(o), ctypes.byref(f))
        message = u.last_error()
        if r == 0:
            lib.lf_field_release(f)
        return r, message
    return call


def capi_open_and_decode(path):
    """Opens (verify 0) and decodes every frame: the first failure."""
    def call():
        lib = u.capi()
        f = ctypes.c_void_p()
        r = lib.lf_field_open(u.lf_ctypes.header_version(), path.encode(), None, ctypes.byref(f))
        if r != 0:
            return r, u.last_error()
        info = u.lf_ctypes.FieldInfo()
        info.size = ctypes.sizeof(info)
        lib.lf_field_get_info(f, ctypes.byref(info))
        n = 3 * info.grid.dims[0] * info.grid.dims[1] * info.grid.dims[2]
        out = (ctypes.c_float * n)()
        result, message = 0, ""
        for k in range(info.frame_count):
            r = lib.lf_field_decode_frame(f, k, out, n)
            if r != 0:
                result, message = r, u.last_error()
                break
        lib.lf_field_release(f)
        return result, message
    return call


def capi_sequence_open(path, fmt=None, **options):
    def call():
        lib = u.capi()
        o = u.lf_ctypes.InputOptions()
        assert lib.lf_input_options_default(ctypes.byref(o)) == 0
        if fmt:
            o.format = fmt.encode()
        for k, v in options.items():
            setattr(o, k, v)
        s = ctypes.c_void_p()
        r = lib.lf_sequence_open(u.lf_ctypes.header_version(), path.encode(), ctypes.byref(o), ctypes.byref(s))
        message = u.last_error()
        if r == 0:
            # Frames are read on demand: read each, as a bake would.
            count = ctypes.c_int32()
            grid = u.lf_ctypes.Grid()
            lib.lf_sequence_get_frame_count(s, ctypes.byref(count))
            lib.lf_sequence_get_grid(s, ctypes.byref(grid))
            n = 3 * grid.dims[0] * grid.dims[1] * grid.dims[2]
            out = (ctypes.c_float * n)()
            for k in range(count.value):
                r = lib.lf_sequence_read_frame(s, k, out, n)
                if r != 0:
                    message = u.last_error()
                    break
            lib.lf_sequence_release(s)
        return r, message
    return call


def capi_save(target):
    """lf_field_save of a valid field to `target`."""
    def call():
        lib = u.capi()
        f = ctypes.c_void_p()
        r = lib.lf_field_open(u.lf_ctypes.header_version(), KIT.asset.encode(), None, ctypes.byref(f))
        assert r == 0, u.last_error()
        r = lib.lf_field_save(f, target.encode())
        message = u.last_error()
        lib.lf_field_release(f)
        return r, message
    return call


def python_open(path):
    return lambda lf: lf.open(path)


def python_load(path, **kw):
    return lambda lf: lf.load_frames(path, **kw)


KIT = None  # set by test_bad_input.py's fixture


# ---------------------------------------------------------------- the rows

def asset_file(work, data, name="bad.lfld"):
    return u.write(os.path.join(work, name), data)


def asset_case(path, python=True):
    return Case(cli=["info", path], capi=capi_open(path), python=python_open(path) if python else None)


def a_missing(work):
    return asset_case(os.path.join(work, "missing.lfld"))


def a_directory(work):
    path = os.path.join(work, "folder.lfld")
    os.mkdir(path)
    return asset_case(path)


def a_empty(work):
    return asset_case(asset_file(work, b""))


def a_text(work):
    return asset_case(asset_file(work, b"not an asset, just some text\n" * 20))


def a_npy_renamed(work):
    return asset_case(asset_file(work, u.read_bytes(KIT.npy)))


def a_cut_in_header(work):
    return asset_case(asset_file(work, KIT.asset_bytes[:100]))


def a_cut_in_half(work):
    return asset_case(asset_file(work, KIT.asset_bytes[:len(KIT.asset_bytes) // 2]))


def a_cut_last_byte(work):
    return asset_case(asset_file(work, KIT.asset_bytes[:-1]))


def a_extra_bytes(work):
    return asset_case(asset_file(work, KIT.asset_bytes + b"\0" * 64))


def a_bad_magic(work):
    return asset_case(asset_file(work, flipped(KIT.asset_bytes, 2)))


def a_header_flip(work):
    return asset_case(asset_file(work, flipped(KIT.asset_bytes, 72)))  # the frame rate, under the header CRC


def a_newer_major(work):
    b = bytearray(KIT.asset_bytes)
    struct.pack_into("<H", b, 8, 2)
    return asset_case(asset_file(work, with_header_crc(bytes(b))))


def a_unknown_codec(work):
    b = bytearray(KIT.asset_bytes)
    struct.pack_into("<I", b, 80, 99)
    return asset_case(asset_file(work, with_header_crc(bytes(b))))


def a_bad_dims(work):
    b = bytearray(KIT.asset_bytes)
    struct.pack_into("<i", b, 24, -8)
    return asset_case(asset_file(work, with_header_crc(bytes(b))))


def a_size_field(work):
    b = bytearray(KIT.asset_bytes)
    struct.pack_into("<Q", b, 16, len(b) + 1000)
    return asset_case(asset_file(work, with_header_crc(bytes(b))))


def a_unit_table_flip(work):
    (table, _), _, _ = KIT.sections()
    return asset_case(asset_file(work, flipped(KIT.asset_bytes, table + 8)))


def a_provenance_flip(work):
    _, (provenance, size), _ = KIT.sections()
    return asset_case(asset_file(work, flipped(KIT.asset_bytes, provenance + size // 2)))


def payload_flipped(work):
    _, _, (payload, size) = KIT.sections()
    return asset_file(work, flipped(KIT.asset_bytes, payload + size // 2))


def a_payload_flip_info(work):
    path = payload_flipped(work)
    return Case(cli=["info", path], capi=capi_open(path), python=python_open(path))


def a_payload_flip_verify(work):
    path = payload_flipped(work)
    return Case(cli=["info", path, "--verify"], capi=capi_open(path, verify=1))


def a_payload_flip_decode(work):
    path = payload_flipped(work)
    return Case(cli=["decode", path, "--out", os.path.join(work, "out.npy")], capi=capi_open_and_decode(path),
                after=no_file(os.path.join(work, "out.npy")))


def a_payload_flip_sample(work):
    path = payload_flipped(work)
    return Case(cli=["sample", path, "--t", "0", "--points", "4,4,4"], capi=capi_open_and_decode(path))


def a_payload_flip_export(work):
    path = payload_flipped(work)
    out = os.path.join(work, "out")
    return Case(cli=["export", path, "--format", "vf", "--out", out])


def a_wrong_extension(work):
    path = asset_file(work, KIT.asset_bytes, name="loop.bin")
    return Case(cli=["info", path])


# ---- .npy input

def npy_case(work, data, name="bad.npy", bake=False, python=True):
    path = u.write(os.path.join(work, name), data)
    cli = ["info", path] if not bake else ["bake", path, "--out", os.path.join(work, "out.lfld"), "--loop", "4",
                                           "--schedule", "crossfade", "-q"]
    return Case(cli=cli, capi=capi_sequence_open(path), python=python_load(path) if python else None)


SHAPE = (6, 4, 4, 4, 3)
VALUES = [0.5] * (6 * 4 * 4 * 4 * 3)


def n_missing(work):
    path = os.path.join(work, "missing.npy")
    return Case(cli=["info", path], capi=capi_sequence_open(path), python=python_load(path))


def n_directory_named_npy(work):
    path = os.path.join(work, "frames.npy")
    os.mkdir(path)
    return Case(cli=["info", path], capi=capi_sequence_open(path), python=python_load(path))


def n_empty(work):
    return npy_case(work, b"")


def n_bad_magic(work):
    return npy_case(work, b"\x93NUMPX" + u.npy_bytes(SHAPE, VALUES)[6:])


def n_cut_header(work):
    return npy_case(work, u.npy_bytes(SHAPE, VALUES)[:40])


def n_float64(work):
    return npy_case(work, u.npy_bytes(SHAPE, VALUES, descr="<f8"))


def n_int32(work):
    return npy_case(work, u.npy_bytes(SHAPE, [0] * len(VALUES), descr="<i4"))


def n_big_endian(work):
    return npy_case(work, u.npy_bytes(SHAPE, VALUES, descr=">f4"))


def n_fortran(work):
    return npy_case(work, u.npy_bytes(SHAPE, VALUES, fortran=True))


def n_four_axes(work):
    return npy_case(work, u.npy_bytes((6, 4, 4, 12), VALUES))


def n_two_components(work):
    return npy_case(work, u.npy_bytes((6, 4, 4, 4, 2), VALUES[: 6 * 64 * 2]))


def n_zero_frames(work):
    return npy_case(work, u.npy_bytes((0, 4, 4, 4, 3), []))


def n_short_data(work):
    return npy_case(work, u.npy_bytes(SHAPE, VALUES)[:-100])


def n_long_data(work):
    return npy_case(work, u.npy_bytes(SHAPE, VALUES) + b"\0" * 48)


def n_huge_shape(work):
    return npy_case(work, u.npy_bytes((100000, 100000, 100000, 100000, 3), [], data=b"\0" * 64))


def n_garbage_header(work):
    return npy_case(work, u.npy_bytes(SHAPE, VALUES, header_text="{'descr': <f4, 'shape': (6, 4}"))


def n_nan(work):
    values = list(VALUES)
    values[3 * 64 * 3 + 7] = float("nan")  # frame 3
    return npy_case(work, u.npy_bytes(SHAPE, values))


def n_inf(work):
    values = list(VALUES)
    values[5] = float("inf")
    return npy_case(work, u.npy_bytes(SHAPE, values))


def n_nan_bake(work):
    values = list(VALUES)
    values[2 * 64 * 3 + 1] = float("nan")
    return npy_case(work, u.npy_bytes(SHAPE, values), bake=True, python=False)


def n_version_9(work):
    return npy_case(work, u.npy_bytes(SHAPE, VALUES, version=(9, 0)))


def n_object_dtype(work):
    return npy_case(work, u.npy_bytes(SHAPE, [], descr="|O", data=b"\0" * 64))


def n_one_frame_bake(work):
    path = u.write(os.path.join(work, "one.npy"), u.npy_bytes((1, 4, 4, 4, 3), [0.5] * 192))
    return Case(cli=["bake", path, "--out", os.path.join(work, "out.lfld"), "--loop", "4", "--schedule", "simple"])


# ---- other input formats

def read_case(work, path, fmt=None, python=True):
    cli = ["info", path] + (["--input-format", fmt] if fmt else [])
    return Case(cli=cli, capi=capi_sequence_open(path, fmt), python=python_load(path) if python else None)


def v_scalar(work):
    b = bytearray(u.read_bytes(KIT.exported["vf"]))
    b[:4] = b"VF_F"
    return read_case(work, u.write(os.path.join(work, "scalar.vf"), bytes(b)))


def v_cut(work):
    return read_case(work, u.write(os.path.join(work, "cut.vf"), u.read_bytes(KIT.exported["vf"])[:500]))


def v_bad_magic(work):
    return read_case(work, u.write(os.path.join(work, "bad.vf"), b"XXXX" + u.read_bytes(KIT.exported["vf"])[4:]))


def v_zero_axis(work):
    b = bytearray(u.read_bytes(KIT.exported["vf"]))
    b[4:6] = b"\0\0"
    return read_case(work, u.write(os.path.join(work, "zero.vf"), bytes(b)))


def v_nan(work):
    b = bytearray(u.read_bytes(KIT.exported["vf"]))
    struct.pack_into("<f", b, 10 + 12 * 5, float("nan"))
    return read_case(work, u.write(os.path.join(work, "nan.vf"), bytes(b)))


def f_garbage(work):
    return read_case(work, u.write(os.path.join(work, "bad.fga"), b"\x00\x01binary junk\xff" * 30))


def f_short(work):
    text = u.read_bytes(KIT.exported["fga"])
    return read_case(work, u.write(os.path.join(work, "short.fga"), text[: len(text) // 2].rsplit(b",", 1)[0] + b",\n"))


def f_word(work):
    text = u.read_bytes(KIT.exported["fga"]).decode()
    lines = text.split("\n")
    lines[4] = "velocity," + lines[4].split(",", 1)[1]
    return read_case(work, u.write(os.path.join(work, "word.fga"), "\n".join(lines).encode()))


def f_nan(work):
    text = u.read_bytes(KIT.exported["fga"]).decode()
    lines = text.split("\n")
    lines[5] = "nan," + lines[5].split(",", 1)[1]
    return read_case(work, u.write(os.path.join(work, "nan.fga"), "\n".join(lines).encode()))


def f_zero_size(work):
    text = u.read_bytes(KIT.exported["fga"]).decode()
    lines = text.split("\n")
    lines[0] = "0,8,8,"
    return read_case(work, u.write(os.path.join(work, "zero.fga"), "\n".join(lines).encode()))


def e_garbage(work):
    return read_case(work, u.write(os.path.join(work, "bad.exr"), b"garbage, not OpenEXR" * 50))


def e_cut(work):
    data = u.read_bytes(KIT.exported["exr"])
    return read_case(work, u.write(os.path.join(work, "cut.exr"), data[: len(data) // 3]))


def e_gap(work):
    folder = os.path.join(work, "frames")
    os.mkdir(folder)
    for k in (0, 1, 3):
        shutil.copy(KIT.exported["exr"], os.path.join(folder, "frame.%04d.exr" % k))
    return Case(cli=["info", folder], capi=capi_sequence_open(folder), python=python_load(folder))


def e_mixed_dims(work):
    folder = os.path.join(work, "frames")
    os.mkdir(folder)
    shutil.copy(KIT.exported["exr"], os.path.join(folder, "frame.0000.exr"))
    other = os.path.join(work, "other")
    u.write_flow_npy(os.path.join(work, "small.npy"), frames=2, n=4)
    KIT.run(["export", os.path.join(work, "small.npy"), "--format", "exr", "--out", other, "--name", "f", "-q"])
    shutil.copy(os.path.join(other, "f.0001.exr"), os.path.join(folder, "frame.0001.exr"))
    return Case(cli=["info", folder], capi=capi_sequence_open(folder), python=python_load(folder))


def d_garbage(work):
    return read_case(work, u.write(os.path.join(work, "bad.vdb"), b"not a VDB file " * 40))


def d_cut(work):
    data = u.read_bytes(KIT.exported["vdb"])
    return read_case(work, u.write(os.path.join(work, "cut.vdb"), data[: len(data) // 2]))


def d_no_grid(work):
    return Case(cli=["info", KIT.exported["vdb"], "--grid", "nothing_here"])


def i_empty_folder(work):
    folder = os.path.join(work, "empty")
    os.mkdir(folder)
    return Case(cli=["info", folder], capi=capi_sequence_open(folder), python=python_load(folder))


def i_unknown_extension(work):
    path = u.write(os.path.join(work, "frames.txt"), b"1 2 3\n")
    return Case(cli=["info", path], capi=capi_sequence_open(path), python=python_load(path))


def i_pattern_no_match(work):
    return Case(cli=["info", os.path.join(work, "frame.%04d.exr")])


# ---- glTF flow lines

def g_garbage(work):
    path = u.write(os.path.join(work, "line.gltf"), b"{ this is not json")
    return bake_with_line(work, path)


def g_glb_garbage(work):
    path = u.write(os.path.join(work, "line.glb"), b"glTF\x02\x00\x00\x00" + b"\xff" * 40)
    return bake_with_line(work, path)


def g_several_lines(work):
    return bake_with_line(work, KIT.scene)


def g_no_such_node(work):
    return bake_with_line(work, KIT.scene, ["--flowline-node", "no such node"])


def g_missing(work):
    return bake_with_line(work, os.path.join(work, "missing.gltf"))


def bake_with_line(work, line, extra=()):
    return Case(cli=["bake", KIT.npy, "--out", os.path.join(work, "out.lfld"), "--loop", "8", "--flowline-file", line]
                + list(extra))


# ---- options (the command line's errors: exit 2)

def bake_args(work, *extra, out="out.lfld"):
    return ["bake", KIT.npy, "--out", os.path.join(work, out), "-q"] + list(extra)


def o_no_out(work):
    return Case(cli=["bake", KIT.npy, "--loop", "8", "--schedule", "simple"])


def o_loop_one(work):
    return Case(cli=bake_args(work, "--loop", "1", "--schedule", "simple"))


def o_loop_word(work):
    return Case(cli=bake_args(work, "--loop", "sixty", "--schedule", "simple"))


def o_loop_auto(work):
    return Case(cli=bake_args(work, "--loop", "auto:8", "--schedule", "simple"))


def o_step(work):
    return Case(cli=bake_args(work, "--loop", "8", "--flowline", "auto", "--step", "-1"))


def o_codec(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", "--codec", "mp3"))


def o_tolerance_lossless(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", "--codec", "raw", "--tolerance", "0.01"))


def o_tolerance_range(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", "--tolerance", "2"))


def o_out_extension(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", out="out.txt"))


def o_channels_no_vdb_out(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", "--channels", "density"))


def o_channels_not_vdb(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", "--channels", "density", out="loop/"))


def o_channel_missing(work):
    return Case(cli=["bake", KIT.exported["vdb"], "--loop", "8", "--schedule", "simple", "--channels", "density",
                     "--out", os.path.join(work, "loop/"), "-q"])


def o_schedule(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "zigzag"))


def o_flowline_text(work):
    return Case(cli=bake_args(work, "--loop", "8", "--flowline", "1,2"))


def o_two_lines(work):
    return Case(cli=bake_args(work, "--loop", "8", "--flowline", "auto", "--flowline-file", KIT.scene))


def o_no_line(work):
    return Case(cli=bake_args(work, "--loop", "8"))


def o_fill(work):
    return Case(cli=bake_args(work, "--loop", "8", "--flowline", "auto", "--fill", "paint"))


def o_input_format(work):
    return Case(cli=["info", KIT.npy, "--input-format", "mp4"])


def o_subcommand(work):
    return Case(cli=["frobnicate", KIT.npy])


def o_json_without_dry_run(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", "--json"))


def o_loop_too_long(work):
    return Case(cli=bake_args(work, "--loop", "40", "--schedule", "crossfade"))


def o_start_too_late(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", "--start", "30"))


def o_voxel_size(work):
    return Case(cli=["info", KIT.npy, "--voxel-size", "0"], capi=capi_sequence_open(KIT.npy, voxel_size=0.0),
                python=python_load(KIT.npy, voxel_size=0.0))


def o_fps_zero(work):
    return Case(cli=["info", KIT.npy, "--fps", "0"], capi=capi_sequence_open(KIT.npy, fps=0.0),
                python=python_load(KIT.npy, fps=0.0))


def o_origin_nan(work):
    def call():
        return capi_sequence_open(KIT.npy, origin=(ctypes.c_double * 3)(float("nan"), 0.0, 0.0))()
    return Case(cli=["info", KIT.npy, "--origin", "nan,0,0"], capi=call,
                python=python_load(KIT.npy, origin=(float("nan"), 0.0, 0.0)))


def o_origin_two(work):
    return Case(cli=["info", KIT.npy, "--origin", "1,2"])


def o_blocks_zero(work):
    return Case(cli=bake_args(work, "--loop", "8", "--flowline", "auto", "--blocks", "0"))


def o_block_size_zero(work):
    return Case(cli=bake_args(work, "--loop", "8", "--flowline", "4,4,0.5 4,4,7.5", "--block-size", "0"))


def o_blend_long(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "crossfade", "--blend", "100"))


def o_seam_blend(work):
    return Case(cli=bake_args(work, "--loop", "8", "--flowline", "auto", "--seam-blend", "-5"))


def o_line_outside(work):
    return Case(cli=bake_args(work, "--loop", "8", "--flowline", "40,40,40 50,50,50"))


def o_sample_nan_time(work):
    return Case(cli=["sample", KIT.asset, "--t", "nan", "--points", "1,1,1"])


def o_points_file_shape(work):
    return Case(cli=["sample", KIT.asset, "--t", "0", "--points-file", KIT.npy])


def o_slices_mismatch(work):
    return Case(cli=["info", KIT.exported["exr"], "--slices", "3"])


def o_resample_zero(work):
    return Case(cli=["export", KIT.asset, "--format", "fga", "--resample", "0,4,4", "--out", os.path.join(work, "out")])


def o_decode_out(work):
    return Case(cli=["decode", KIT.asset, "--out", os.path.join(work, "x.exr")])


def o_verify_input(work):
    return Case(cli=["info", KIT.npy, "--verify"])


def o_export_format(work):
    return Case(cli=["export", KIT.asset, "--format", "obj", "--out", os.path.join(work, "out")])


def o_vdb_option_other_format(work):
    return Case(cli=["export", KIT.asset, "--format", "exr", "--vdb-half", "--out", os.path.join(work, "out")])


def o_gltf_from_crossfade(work):
    return Case(cli=["export", KIT.asset, "--format", "gltf", "--out", os.path.join(work, "out")])


def o_sample_no_time(work):
    return Case(cli=["sample", KIT.asset, "--points", "1,1,1"])


def o_sample_bad_points(work):
    return Case(cli=["sample", KIT.asset, "--t", "0", "--points", "1,1"])


def o_metrics_range(work):
    return Case(cli=["metrics", KIT.asset, "--input", KIT.npy, "--start", "30"])


def o_threads(work):
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", "--threads", "-3"))


# ---- outputs

def no_file(path):
    def check():
        assert not os.path.exists(path), path + " exists"
        assert not u.temp_names(os.path.dirname(path) or "."), "temporary files left: %s" % u.temp_names(os.path.dirname(path))
    return check


def w_missing_folder(work):
    out = os.path.join(work, "no", "such", "out.lfld")
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", out=out), capi=capi_save(out))


def w_out_is_folder(work):
    out = os.path.join(work, "out.lfld")
    os.mkdir(out)

    def after():
        assert os.path.isdir(out) and not os.listdir(out), "the folder under the output name changed"
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", out=out), capi=capi_save(out), after=after)


def w_through_file(work):
    blocker = u.write(os.path.join(work, "plain"), b"a file, not a folder")
    out = os.path.join(blocker, "out.lfld")
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", out=out), capi=capi_save(out))


def w_export_into_file(work):
    blocker = u.write(os.path.join(work, "plain"), b"a file, not a folder")
    return Case(cli=["export", KIT.asset, "--format", "vf", "--out", blocker])


def w_preview_into_file(work):
    blocker = u.write(os.path.join(work, "plain"), b"a file, not a folder")
    return Case(cli=["preview", KIT.asset, "--out", blocker, "-q"])


def w_decode_missing_folder(work):
    out = os.path.join(work, "no", "out.npy")
    return Case(cli=["decode", KIT.asset, "--out", out])


def w_full_disk(work):
    out = os.path.join(work, "out.lfld")
    u.write(out, b"the previous file")

    def after():
        assert u.read_bytes(out) == b"the previous file"
        assert not u.temp_names(work)
    return Case(cli=["bake", KIT.npy, "--out", out, "--loop", "8", "--schedule", "simple", "--codec", "raw", "-q"],
                after=after, preexec=u.file_size_limit(4096))


def w_proc(work):
    out = "/proc/loopfield-faults-test.lfld"
    return Case(cli=bake_args(work, "--loop", "8", "--schedule", "simple", out=out), capi=capi_save(out))


# ---- the C ABI alone

def c_null_path(work):
    def call():
        lib = u.capi()
        f = ctypes.c_void_p()
        return lib.lf_field_open(u.lf_ctypes.header_version(), None, None, ctypes.byref(f)), u.last_error()
    return Case(capi=call)


def c_version(work):
    def call():
        lib = u.capi()
        f = ctypes.c_void_p()
        r = lib.lf_field_open(u.lf_ctypes.make_version(9, 0, 0), KIT.asset.encode(), None, ctypes.byref(f))
        return r, u.last_error()
    return Case(capi=call)


def c_struct_size(work):
    def call():
        lib = u.capi()
        f = ctypes.c_void_p()
        o = u.field_options()
        o.size = 20
        return lib.lf_field_open(u.lf_ctypes.header_version(), KIT.asset.encode(), ctypes.byref(o), ctypes.byref(f)), \
            u.last_error()
    return Case(capi=call)


def with_field(body):
    def call():
        lib = u.capi()
        f = ctypes.c_void_p()
        assert lib.lf_field_open(u.lf_ctypes.header_version(), KIT.asset.encode(), None, ctypes.byref(f)) == 0
        try:
            r = body(lib, f)
            return r, u.last_error()
        finally:
            lib.lf_field_release(f)
    return call


def c_nan_time(work):
    xyz, out = (ctypes.c_float * 3)(1, 1, 1), (ctypes.c_float * 3)()
    return Case(capi=with_field(lambda lib, f: lib.lf_sample(f, float("nan"), xyz, out)))


def c_nan_point(work):
    xyz, out = (ctypes.c_float * 3)(1, float("inf"), 1), (ctypes.c_float * 3)()
    return Case(capi=with_field(lambda lib, f: lib.lf_sample(f, 0.0, xyz, out)))


def c_frame_range(work):
    out = (ctypes.c_float * (3 * 512))()
    return Case(capi=with_field(lambda lib, f: lib.lf_field_decode_frame(f, 8, out, 3 * 512)))


def c_small_buffer(work):
    out = (ctypes.c_float * 30)()
    return Case(capi=with_field(lambda lib, f: lib.lf_field_decode_frame(f, 0, out, 30)))


def c_unaligned_borrow(work):
    data = ctypes.create_string_buffer(KIT.asset_bytes, len(KIT.asset_bytes) + 8)

    def call():
        lib = u.capi()
        f = ctypes.c_void_p()
        address = ctypes.addressof(data) + (1 if ctypes.addressof(data) % 8 == 0 else 0)
        r = lib.lf_field_open_memory(u.lf_ctypes.header_version(), address, len(KIT.asset_bytes),
                                     u.lf_ctypes.LF_BUFFER_BORROW, None, ctypes.byref(f))
        return r, u.last_error()
    return Case(capi=call)


def c_bake_short_input(work):
    def call():
        lib = u.capi()
        s, f = ctypes.c_void_p(), ctypes.c_void_p()
        o = u.lf_ctypes.InputOptions()
        lib.lf_input_options_default(ctypes.byref(o))
        assert lib.lf_sequence_open(u.lf_ctypes.header_version(), KIT.npy.encode(), ctypes.byref(o), ctypes.byref(s)) == 0
        b = u.lf_ctypes.BakeOptions()
        lib.lf_bake_options_default(ctypes.byref(b))
        b.schedule, b.loop = u.lf_ctypes.LF_SCHEDULE_CROSSFADE, 40
        e = u.lf_ctypes.EncodeOptions()
        lib.lf_encode_options_default(ctypes.byref(e))
        r = lib.lf_bake(s, ctypes.byref(b), ctypes.byref(e), ctypes.byref(f))
        message = u.last_error()
        lib.lf_sequence_release(s)
        return r, message
    return Case(capi=call)


MAKERS = {name: fn for name, fn in globals().items()
          if callable(fn) and name[:2] in ("a_", "n_", "v_", "f_", "e_", "d_", "i_", "g_", "o_", "w_", "c_")}
