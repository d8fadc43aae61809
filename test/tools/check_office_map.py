#!/usr/bin/env python3
"""The committed office map (config/worlds/office_floor.pgm and .yaml) is exactly what
scripts/make_office_map.py writes: regenerates both into a temporary directory and compares
the bytes. Usage: check_office_map.py REPO_ROOT"""
import filecmp
import subprocess
import sys
import tempfile
from pathlib import Path

root = Path(sys.argv[1])
with tempfile.TemporaryDirectory() as out:
    subprocess.run([sys.executable, str(root / "scripts" / "make_office_map.py"), out], check=True)
    stale = [name for name in ("office_floor.pgm", "office_floor.yaml")
             if not filecmp.cmp(Path(out) / name, root / "config" / "worlds" / name, shallow=False)]
if stale:
    print("config/worlds: %s differ from scripts/make_office_map.py's output; run it and "
          "commit the result" % ", ".join(stale))
    sys.exit(1)
print("office map: the committed files are the generator's output")
