#!/usr/bin/env python3
"""docs/format.md in step with the code: the format version (asset.hpp), every unit mode
(unit_codec.hpp's UnitMode) and every codec value (codec.hpp's Codec) appear in the document
with the numbers the code gives them.

usage: check_format_doc.py SOURCE_ROOT
"""
import re
import sys


def enum_values(text, name):
    body = re.search(r"enum class " + name + r"\s*:\s*std::uint\d+_t\s*\{(.*?)\};", text, re.S).group(1)
    body = re.sub(r"//[^\n]*", "", body)
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"(\w+)\s*=\s*(\d+)", body)}


def main():
    root = sys.argv[1]
    read = lambda path: open(f"{root}/{path}").read()
    asset = read("core/runtime/include/loopfield/asset.hpp")
    major = int(re.search(r"format_major = (\d+);", asset).group(1))
    minor = int(re.search(r"format_minor = (\d+);", asset).group(1))
    modes = enum_values(read("core/runtime/src/codec/unit_codec.hpp"), "UnitMode")
    codecs = enum_values(read("core/runtime/include/loopfield/codec.hpp"), "Codec")
    doc = read("docs/format.md")
    errors = []
    if not doc.startswith(f"# The `.lfld` asset, format version {major}.{minor}\n"):
        errors.append(f"the title does not name format version {major}.{minor}")
    if f"| format major version ({major})" not in doc:
        errors.append(f"the header table does not give major version {major}")
    if f"| format minor version ({minor};" not in doc:
        errors.append(f"the header table does not give minor version {minor}")
    if not re.search(rf"^- {major}\.{minor}: ", doc, re.M):
        errors.append(f"the Versions list has no entry for {major}.{minor}")
    mode_row = re.search(r"^\| 16 +\| u32 +\| mode: (.*)\|$", doc, re.M)
    listed = [int(n) for n in re.findall(r"(?:^|, )(\d+) ", mode_row.group(1))] if mode_row else []
    if sorted(listed) != sorted(modes.values()):
        errors.append(f"the unit table lists modes {sorted(listed)}, the code has {sorted(modes.values())} ({modes})")
    codec_row = re.search(r"^\| 80 +\| u32 +\| codec: (.*)\|$", doc, re.M)
    documented = {name: int(n) for n, name in re.findall(r"(?:^|, )(\d+) (\w+)", codec_row.group(1))} if codec_row else {}
    if documented != codecs:
        errors.append(f"the header table lists codecs {documented}, the code has {codecs}")
    if errors:
        print("\n".join("docs/format.md: " + e for e in errors))
        return 1
    print(f"docs/format.md: format {major}.{minor}, unit modes {sorted(modes.values())}, codecs {codecs}: as the code")
    return 0


if __name__ == "__main__":
    sys.exit(main())
