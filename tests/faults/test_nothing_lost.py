"""Faults, with nothing lost (docs/errors.md, "Writes: nothing lost"):

- every writer of the CLI and the C ABI's lf_field_save, with a full disk (a file-size limit,
  RLIMIT_FSIZE, in the child: no root, no tmpfs): the previous file under the name is intact byte for
  byte, or there is none; no temporary file is left; the message names the file and says it was not
  written;
- bakes killed with SIGKILL at random instants of their run: the name holds the previous file, nothing,
  or a whole valid asset; no temporary file is visible (O_TMPFILE), and none after the next write;
- bakes stopped with Ctrl-C (SIGINT): exit 130, "interrupted", the previous file intact, no temporary file;
- temporary files of dead writers are removed by the next write into their directory, a live writer's not;
- an asset truncated under an open field: read (the C ABI's default) it stays usable; mapped, the process
  dies of SIGBUS, as docs/errors.md says.
"""
import errno
import fcntl
import os
import random
import shutil
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import faults_util as u

PREVIOUS = b"the previous file, which must survive\n" * 4
LIMIT = 1000  # bytes a child may write to one file: less than any output below


@pytest.fixture(scope="module")
def root():
    path = os.path.join(u.scratch_root(), "nothing_lost")
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


@pytest.fixture(scope="module")
def small(root):
    """An 8^3 input of 24 frames and its crossfade loop."""
    npy = u.write_flow_npy(os.path.join(root, "small.npy"), frames=24, n=8)
    asset = os.path.join(root, "small.lfld")
    r = u.run_cli(["bake", npy, "--out", asset, "--loop", "8", "--schedule", "crossfade", "--codec", "raw", "-q"])
    assert r.returncode == 0, r.stderr
    return npy, asset


@pytest.fixture(scope="module")
def slow(root):
    """A 24^3 input of 48 frames: its staggered, projected bake runs a few tenths of a second."""
    return u.write_flow_npy(os.path.join(root, "slow.npy"), frames=48, n=24)


def slow_bake(npy, out):
    return [u.cli_path(), "bake", npy, "--out", out, "--loop", "24", "--flowline", "auto", "--project", "-q"]


def o_tmpfile_supported(directory):
    if not hasattr(os, "O_TMPFILE"):
        return False
    try:
        os.close(os.open(directory, os.O_TMPFILE | os.O_WRONLY, 0o600))
        return True
    except OSError:
        return False


# ---------------------------------------------------------------- a full disk, for every writer

def writers(npy, asset, out):
    """(name, CLI arguments, the file the first failing write targets)."""
    return [
        ("bake .lfld", ["bake", npy, "--out", out + "/loop.lfld", "--loop", "8", "--schedule", "crossfade",
                        "--codec", "raw"], out + "/loop.lfld"),
        ("bake .npy", ["bake", npy, "--out", out + "/loop.npy", "--loop", "8", "--schedule", "crossfade"],
         out + "/loop.npy"),
        ("decode", ["decode", asset, "--out", out + "/decoded.npy"], out + "/decoded.npy"),
        ("export exr", ["export", asset, "--format", "exr", "--out", out, "--name", "f"], out + "/f.0000.exr"),
        ("export vf", ["export", asset, "--format", "vf", "--out", out, "--name", "f"], out + "/f.0000.vf"),
        ("export fga", ["export", asset, "--format", "fga", "--out", out, "--name", "f"], out + "/f.0000.fga"),
        ("export vdb", ["export", asset, "--format", "vdb", "--out", out, "--name", "f"], out + "/f.0000.vdb"),
        ("export npy", ["export", asset, "--format", "npy", "--out", out, "--name", "f"], out + "/f.npy"),
        ("export gltf", ["export", asset, "--format", "gltf", "--flowline-file", "SCENE", "--flowline-node",
                         "flowline", "--out", out, "--name", "f"], out + "/f.gltf"),
        ("export glb", ["export", asset, "--format", "gltf", "--glb", "--flowline-file", "SCENE", "--flowline-node",
                        "flowline", "--out", out, "--name", "f"], out + "/f.glb"),
        ("preview", ["preview", asset, "--out", out, "--particles", "50"], out + "/jumps.png"),
        ("sample --out", ["sample", asset, "--t", "0", "--points", " ".join(["1,1,1"] * 200), "--out",
                          out + "/v.npy"], out + "/v.npy"),
    ]


WRITER_NAMES = [w[0] for w in writers("", "", "")]
@pytest.fixture(scope="module")
def scene(root, small):
    """A glTF flow line for the glTF exports (a staggered bake's debug scene)."""
    npy, _ = small
    stag = os.path.join(root, "stag.lfld")
    r = u.run_cli(["bake", npy, "--out", stag, "--loop", "8", "--flowline", "4,4,0.5 4,4,7.5", "--blocks", "4",
                   "--block-size", "4", "-q"])
    assert r.returncode == 0, r.stderr
    r = u.run_cli(["export", stag, "--format", "gltf", "--out", os.path.join(root, "scene"), "-q"])
    assert r.returncode == 0, r.stderr
    return os.path.join(root, "scene", "stag.gltf")


@pytest.mark.parametrize("previous", [True, False], ids=["over a file", "no file"])
@pytest.mark.parametrize("writer", WRITER_NAMES)
def test_full_disk(root, small, scene, writer, previous):
    npy, asset = small
    out = os.path.join(root, "full", writer.replace(" ", "_").replace("-", "") + ("_over" if previous else "_new"))
    os.makedirs(out)
    name, args, target = next(w for w in writers(npy, asset, out) if w[0] == writer)
    args = [scene if a == "SCENE" else a for a in args]
    if previous:
        u.write(target, PREVIOUS)
    r = u.run_cli(args, preexec_fn=u.file_size_limit(LIMIT))
    assert r.returncode == 1, "%s: exit %d\n%s%s" % (writer, r.returncode, r.stdout, r.stderr)
    assert target + ": " in r.stderr and "not written" in r.stderr, r.stderr
    assert ("the file already there is unchanged" if previous else "no file created") in r.stderr, r.stderr
    if previous:
        assert u.read_bytes(target) == PREVIOUS, writer + ": the previous file changed"
    else:
        assert not os.path.exists(target), writer + ": a file was left under the name"
    assert not u.temp_names(out), u.temp_names(out)
    # Nothing else half-written: the folder holds the previous file at most.
    assert sorted(os.listdir(out)) == ([os.path.basename(target)] if previous else []), os.listdir(out)


def test_full_disk_through_the_c_abi(root, small):
    """lf_field_save with a file-size limit, in a child process (the limit is per process)."""
    _, asset = small
    out = os.path.join(root, "full", "capi")
    os.makedirs(out)
    target = os.path.join(out, "saved.lfld")
    u.write(target, PREVIOUS)
    child = textwrap.dedent("""
        import ctypes, sys
        sys.path.insert(0, %r)
        import faults_util as u
        lib = u.capi()
        f = ctypes.c_void_p()
        assert lib.lf_field_open(u.lf_ctypes.header_version(), %r.encode(), None, ctypes.byref(f)) == 0
        r = lib.lf_field_save(f, %r.encode())
        print(u.result_name(r)); print(u.last_error())
    """ % (u.HERE, asset, target))
    r = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, timeout=60,
                       preexec_fn=u.file_size_limit(LIMIT))
    assert r.returncode == 0, r.stderr
    result, message = r.stdout.splitlines()[:2]
    assert result == "LF_ERROR_IO", r.stdout
    assert "lf_field_save: " + target + ": cannot write: File too large; not written (the file already there is unchanged)" \
        in message, message
    assert u.read_bytes(target) == PREVIOUS
    assert not u.temp_names(out)


# ---------------------------------------------------------------- killed bakes

def run_and_kill(args, delay, sig):
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(delay)
    if p.poll() is None:
        p.send_signal(sig)
    out, err = p.communicate(timeout=60)
    return p.returncode, out.decode(), err.decode()


def test_sigkill_at_random_instants(root, slow):
    """SIGKILL at 18 random instants over the bake's run (10 .lfld bakes, 8 .npy bakes, which write while
    they bake), half of them over a previous file."""
    work = os.path.join(root, "killed")
    os.makedirs(work)
    unnamed = o_tmpfile_supported(work)
    timings = {}
    for kind in ("lfld", "npy"):  # how long an unkilled bake runs
        start = time.monotonic()
        r = subprocess.run(slow_bake(slow, os.path.join(work, "reference." + kind)), capture_output=True, timeout=120)
        assert r.returncode == 0, r.stderr
        timings[kind] = time.monotonic() - start
    reference = {k: u.read_bytes(os.path.join(work, "reference." + k)) for k in timings}
    rng = random.Random(15)
    outcomes = {"previous": 0, "none": 0, "new": 0}
    seen_in_window = 0
    for i, kind in enumerate(["lfld"] * 10 + ["npy"] * 8):
        target = os.path.join(work, "out%d.%s" % (i, kind))
        previous = i % 2 == 0
        if previous:
            u.write(target, PREVIOUS)
        delay = rng.uniform(0.0, 1.1 * timings[kind])
        code, _, err = run_and_kill(slow_bake(slow, target), delay, signal.SIGKILL)
        assert code in (0, -signal.SIGKILL), "kill %d at %.2f s: exit %s\n%s" % (i, delay, code, err)
        if not os.path.exists(target):
            assert not previous, "kill %d at %.2f s: the previous file is gone" % (i, delay)
            outcomes["none"] += 1
        elif u.read_bytes(target) == PREVIOUS:
            outcomes["previous"] += 1
        else:
            # The whole new file: the same bytes as the unkilled bake (the bake is deterministic).
            assert u.read_bytes(target) == reference[kind], "kill %d at %.2f s: %s holds neither" % (i, delay, target)
            outcomes["new"] += 1
        left = u.temp_names(work)
        if left:
            # Only in the instant between linkat and rename, or where there is no O_TMPFILE.
            seen_in_window += 1
            assert not unnamed or all(n.endswith(tuple("0123456789abcdef")) for n in left), left
    # The next write into the folder removes what a dead writer left.
    r = subprocess.run(slow_bake(slow, os.path.join(work, "after.lfld")), capture_output=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert not u.temp_names(work), u.temp_names(work)
    if unnamed:
        assert seen_in_window <= 1, "%d kills left a visible temporary file despite O_TMPFILE" % seen_in_window
    print("SIGKILL outcomes:", outcomes, "unkilled run %.2f s (.lfld), %.2f s (.npy)" % (timings["lfld"], timings["npy"]))
    assert outcomes["previous"] + outcomes["none"] >= 6, "too few kills landed before the rename: %s" % outcomes


def test_sigint_interrupts_the_bake(root, slow):
    """Ctrl-C (SIGINT) while the bake runs: exit 130, 'interrupted', nothing written, no temporary file."""
    work = os.path.join(root, "interrupted")
    os.makedirs(work)
    timings = {}
    for kind in ("lfld", "npy"):  # how long an uninterrupted bake runs here, so the signals land inside it
        start = time.monotonic()
        r = subprocess.run(slow_bake(slow, os.path.join(work, "reference." + kind)), capture_output=True, timeout=120)
        assert r.returncode == 0, r.stderr
        timings[kind] = time.monotonic() - start
    rng = random.Random(2)
    interrupted = 0
    for i, kind in enumerate(["lfld", "npy", "lfld", "npy", "lfld", "lfld"]):
        target = os.path.join(work, "out%d.%s" % (i, kind))
        if i % 2 == 0:
            u.write(target, PREVIOUS)
        # With SIGINT at its default: a shell's background job (a CI script's `&`) inherits it ignored,
        # and the tool rightly keeps an ignored Ctrl-C ignored.
        p = subprocess.Popen(slow_bake(slow, target), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        # The handler is in place once the bake reads its input: wait for its first line.
        first = p.stdout.readline().decode()
        assert first.startswith("input"), first
        time.sleep(rng.uniform(0.1, 0.6) * timings[kind])
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        err = err.decode()
        if p.returncode == 0:  # finished before the signal came
            continue
        if p.returncode == -signal.SIGINT:
            # The signal came as the process ended, after the bake had put its handler away: what
            # it wrote must be the whole new file, as an uninterrupted bake writes it.
            assert u.read_bytes(target) == u.read_bytes(os.path.join(work, "reference." + kind)), (
                "died of SIGINT with %s not the finished bake's\n%s" % (target, err))
            continue
        interrupted += 1
        assert p.returncode == 130, "exit %d (a CLI without the Ctrl-C handler dies of SIGINT: -2)\n%s" % (
            p.returncode, err)
        assert "loopfield: interrupted (Ctrl-C): bake cancelled; nothing was written" in err, err
        if i % 2 == 0:
            assert u.read_bytes(target) == PREVIOUS
        else:
            assert not os.path.exists(target)
        assert not u.temp_names(work), u.temp_names(work)
    assert interrupted >= 4, "only %d of 6 bakes were still running at the signal" % interrupted


# ---------------------------------------------------------------- temporary files of dead writers

def test_stale_temp_files_are_removed_by_the_next_write(root, small):
    npy, asset = small
    work = os.path.join(root, "stale")
    os.makedirs(work)
    dead = u.write(os.path.join(work, "loop.lfld.tmp-0123456789abcdef"), b"left by a killed writer")
    live = u.write(os.path.join(work, "other.npy.tmp-fedcba9876543210"), b"a writer still at work")
    not_ours = u.write(os.path.join(work, "notes.tmp-keep"), b"not a loopfield name")
    held = os.open(live, os.O_RDONLY)
    try:
        fcntl.flock(held, fcntl.LOCK_EX)  # as a live writer holds it
        r = u.run_cli(["decode", asset, "--out", os.path.join(work, "decoded.npy")])
        assert r.returncode == 0, r.stderr
        assert not os.path.exists(dead), "a dead writer's temporary file stayed"
        assert os.path.exists(live), "a live writer's temporary file was removed"
        assert os.path.exists(not_ours)
    finally:
        os.close(held)


# ---------------------------------------------------------------- an asset truncated under an open field

TRUNCATE_CHILD = """
import ctypes, os, sys
sys.path.insert(0, %(here)r)
import faults_util as u
lib = u.capi()
o = u.field_options(map_file=%(map)d)
f = ctypes.c_void_p()
assert lib.lf_field_open(u.lf_ctypes.header_version(), %(path)r.encode(), ctypes.byref(o), ctypes.byref(f)) == 0
os.truncate(%(path)r, 300)  # the header stays; every unit is gone
out = (ctypes.c_float * (3 * 512))()
results = [lib.lf_field_decode_frame(f, k, out, 3 * 512) for k in range(8)]
print("decoded", results)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="SIGBUS of a shrunk mapping: Linux")
@pytest.mark.parametrize("mapped", [0, 1], ids=["read (default)", "mapped"])
def test_truncated_under_a_mapping(root, small, mapped):
    _, asset = small
    path = os.path.join(root, "truncated%d.lfld" % mapped)
    shutil.copy(asset, path)
    r = subprocess.run([sys.executable, "-c", TRUNCATE_CHILD % {"here": u.HERE, "map": mapped, "path": path}],
                       capture_output=True, text=True, timeout=60)
    if mapped:
        assert r.returncode == -signal.SIGBUS, "exit %d: %s %s" % (r.returncode, r.stdout, r.stderr)
    else:
        assert r.returncode == 0, r.stderr
        assert "decoded [0, 0, 0, 0, 0, 0, 0, 0]" in r.stdout, r.stdout
