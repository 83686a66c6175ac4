"""Write the force regression test's scene and reference (tests/_force_scene.py describes both):

    PYTHONPATH=src python tests/data/make_force_reference.py            # the reference, same scene
    PYTHONPATH=src python tests/data/make_force_reference.py --scene    # a new scene too
    PYTHONPATH=src python tests/data/make_force_reference.py --new      # add the variants it lacks

Run it only when the physics is meant to change (a new contact law, a corrected formula), and say in
the commit why the forces changed; a faster or reorganised contact loop must pass the test as it is.
`--new` adds the arrays of variants new to _force_scene.VARIANTS (a new reading) and keeps the others
as they are.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import _force_scene  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", action="store_true", help=f"also write a new {_force_scene.SCENE_FILE.name}")
    parser.add_argument("--new", action="store_true", help="keep the reference's arrays, add those of new variants")
    args = parser.parse_args()
    if args.scene and args.new:
        parser.error("--new keeps the reference, which a new scene would invalidate")
    if args.scene:
        print(f"wrote {_force_scene.make_scene()}")
    with tempfile.TemporaryDirectory(prefix="force-reference-") as tmp:
        print(f"wrote {_force_scene.write_reference(Path(tmp), only_new=args.new)}")


if __name__ == "__main__":
    main()
