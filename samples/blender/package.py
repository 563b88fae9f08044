"""Zips the add-on for Blender's Install Add-on (Edit > Preferences > Add-ons > Install):

    python3 samples/blender/package.py loopfield_loop.zip
"""
import os
import sys
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
ADDON = "loopfield_loop"


def package(zip_path):
    """The add-on folder as Blender installs it: loopfield_loop/__init__.py ... at the zip's root."""
    with zipfile.ZipFile(zip_path, "w", zipfile.ZIP_DEFLATED) as z:
        for root, dirs, files in os.walk(os.path.join(HERE, ADDON)):
            dirs[:] = [d for d in dirs if d != "__pycache__"]
            for name in sorted(files):
                path = os.path.join(root, name)
                z.write(path, os.path.relpath(path, HERE))
    return zip_path


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: package.py OUT.zip")
    print(package(sys.argv[1]))
