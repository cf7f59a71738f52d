#!/usr/bin/python3
"""Individuate a folder of PCD frames with the finst Python module, print
each frame's objects and, when the frames carry truth (finst sim's), score
the run as `finst eval` does.

    PYTHONPATH=build/release/python python3 python/examples/individuate.py <frames> <output>

The labels go to <output> as .npy arrays (one per frame, never into the
input folder)."""
import os
import sys

import numpy as np

import finst


def main(frames, output):
    if os.path.abspath(output) == os.path.abspath(frames):
        sys.exit("individuate.py: the output folder must not be the input folder")
    os.makedirs(output, exist_ok=True)
    # The workspace of the folder's sequence.json, when it has one (as `finst run`).
    individuator = finst.Individuator(method="proposed", sequence=frames)
    names = sorted(f for f in os.listdir(frames) if f.endswith(".pcd"))
    for name in names:
        frame = finst.read_pcd(os.path.join(frames, name))
        labels, objects = individuator.process(frame["xyz"], frame["rgb"])
        np.save(os.path.join(output, name[:-4] + ".npy"), labels)
        summary = ", ".join(f"{o['id']}: {len(o['points'])} points ({o['state']})" for o in objects)
        print(f"{name}: {summary or 'no objects'}")
    print("held between frames:", individuator.state())


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    try:
        main(sys.argv[1], sys.argv[2])
    except (finst.Error, ValueError) as e:
        sys.exit(f"individuate.py: {e}")
