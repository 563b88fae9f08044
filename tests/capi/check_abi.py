#!/usr/bin/env python3
"""The C ABI's surface, checked several ways that must agree:
- libloopfield (the runtime) exports exactly the functions loopfield.h declares with
  LF_API, and libloopfield_bake exactly those of loopfield.h and loopfield_bake.h;
  neither exports anything but lf_* (the version script);
- libloopfield needs no library of the offline bake (OpenEXR, Imath, OpenVDB, kissfft,
  ...): what an engine ships links zstd, zfp and zlib only;
- the C# DllImport declarations (every .cs file under CSHARP_DIR) wrap the runtime's
  functions, the same names with the same number of parameters.

usage: check_abi.py RUNTIME_HEADER BAKE_HEADER RUNTIME_LIBRARY BAKE_LIBRARY CSHARP_DIR
"""
import os
import re
import subprocess
import sys

# Libraries of the offline bake that the runtime must not need (DT_NEEDED name prefixes).
BAKE_ONLY_LIBRARIES = ("libOpenEXR", "libImath", "libIex", "libIlmThread", "libopenvdb", "libtbb",
                       "libblosc", "libkissfft", "libboost")


def header_functions(path):
    text = open(path).read()
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    found = {}
    for m in re.finditer(r"LF_API\s+[^;]*?\bLF_CALL\s+(lf_\w+)\s*\(([^)]*)\)\s*;", text, flags=re.S):
        params = m.group(2).strip()
        found[m.group(1)] = 0 if params in ("", "void") else params.count(",") + 1
    return found


def exported_symbols(path):
    out = subprocess.run(["nm", "-D", "--defined-only", path], check=True, capture_output=True, text=True).stdout
    symbols = set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 3:
            symbols.add(parts[2].split("@")[0])
    return symbols


def csharp_functions(path):
    text = open(path).read()
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"\[\s*MarshalAs\([^)]*\)\s*\]", "", text)  # parameter attributes hold parentheses
    found = {}
    for m in re.finditer(r"static\s+extern\s+[\w\.\*\[\]<>]+\s+(lf_\w+)\s*\(([^)]*)\)\s*;", text, flags=re.S):
        params = m.group(2).strip()
        found[m.group(1)] = 0 if params == "" else params.count(",") + 1
    return found


def needed_libraries(path):
    out = subprocess.run(["readelf", "-d", path], check=True, capture_output=True, text=True).stdout
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", out)


def csharp_dir_functions(directory):
    found = {}
    for root, _, files in os.walk(directory):
        for name in files:
            if name.endswith(".cs"):
                found.update(csharp_functions(os.path.join(root, name)))
    return found


def compare(errors, what, declared, exported):
    not_lf = sorted(s for s in exported if not s.startswith("lf_"))
    if not_lf:
        errors.append(f"{what} exports symbols that are not lf_*: {not_lf[:20]}{' ...' if len(not_lf) > 20 else ''}")
    for name in sorted(set(declared) - exported):
        errors.append(f"{what}: declared but not exported: {name}")
    for name in sorted(exported - set(declared)):
        errors.append(f"{what}: exported but not declared in its headers: {name}")


def main():
    runtime_header, bake_header, runtime_library, bake_library, csharp_dir = sys.argv[1:6]
    runtime = header_functions(runtime_header)
    bake = header_functions(bake_header)
    errors = []
    if len(runtime) < 15 or len(bake) < 15:
        errors.append(f"only {len(runtime)} + {len(bake)} functions parsed from the headers: the parser is broken")
    for name in sorted(set(runtime) & set(bake)):
        errors.append(f"{name} is declared in both headers")
    compare(errors, "libloopfield", runtime, exported_symbols(runtime_library))
    compare(errors, "libloopfield_bake", {**runtime, **bake}, exported_symbols(bake_library))
    needed = needed_libraries(runtime_library)
    for lib in needed:
        if lib.startswith(BAKE_ONLY_LIBRARIES):
            errors.append(f"libloopfield needs {lib}, a library of the offline bake")
    wrapped = csharp_dir_functions(csharp_dir)
    for name in sorted(set(runtime) - set(wrapped)):
        errors.append(f"missing from the C# wrapper: {name}")
    for name in sorted(set(wrapped) - set(runtime)):
        errors.append(f"in the C# wrapper but not in the runtime header: {name}")
    for name in sorted(set(runtime) & set(wrapped)):
        if runtime[name] != wrapped[name]:
            errors.append(f"{name}: {runtime[name]} parameters in C, {wrapped[name]} in C#")
    if errors:
        print("\n".join(errors))
        return 1
    print(f"libloopfield: {len(runtime)} functions, declared == exported == C# wrapper; needs {', '.join(needed)}")
    print(f"libloopfield_bake: {len(runtime) + len(bake)} functions, declared == exported; only lf_* exported")
    return 0


if __name__ == "__main__":
    sys.exit(main())
