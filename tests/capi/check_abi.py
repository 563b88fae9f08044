#!/usr/bin/env python3
"""The C ABI's surface, three ways that must agree:
the functions loopfield.h declares with LF_API, the dynamic symbols libloopfield.so
exports (only lf_*, nothing else: the version script), and the C# DllImport
declarations of the Unity wrapper (same names, same number of parameters).

usage: check_abi.py HEADER LIBRARY CSHARP_FILE
"""
import re
import subprocess
import sys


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


def main():
    header, library, csharp = sys.argv[1:4]
    declared = header_functions(header)
    exported = exported_symbols(library)
    wrapped = csharp_functions(csharp)
    errors = []
    if len(declared) < 30:
        errors.append(f"only {len(declared)} functions parsed from {header}: the parser is broken")
    not_lf = sorted(s for s in exported if not s.startswith("lf_"))
    if not_lf:
        errors.append(f"exported symbols that are not lf_*: {not_lf[:20]}{' ...' if len(not_lf) > 20 else ''}")
    for name in sorted(set(declared) - exported):
        errors.append(f"declared but not exported: {name}")
    for name in sorted(exported - set(declared)):
        errors.append(f"exported but not declared in the header: {name}")
    for name in sorted(set(declared) - set(wrapped)):
        errors.append(f"missing from the C# wrapper: {name}")
    for name in sorted(set(wrapped) - set(declared)):
        errors.append(f"in the C# wrapper but not in the header: {name}")
    for name in sorted(set(declared) & set(wrapped)):
        if declared[name] != wrapped[name]:
            errors.append(f"{name}: {declared[name]} parameters in C, {wrapped[name]} in C#")
    if errors:
        print("\n".join(errors))
        return 1
    print(f"{len(declared)} functions: declared == exported == C# wrapper; only lf_* exported")
    for name in sorted(declared):
        print(f"  {name}({declared[name]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
