#!/usr/bin/python3
"""Converts a ground-truth disparity .npz (one float array, NaN or inf where unknown) into a raw
file for the C++ tests: int32 width, int32 height, then width*height little-endian float32, with
every unknown value written as NaN. Uses Debian's python3-numpy."""
import sys

import numpy as np


def main() -> int:
    if len(sys.argv) != 3:
        print("usage: npz_to_raw.py IN.npz OUT.raw", file=sys.stderr)
        return 2
    with np.load(sys.argv[1]) as data:
        disparity = np.asarray(data[data.files[0]], dtype=np.float32)
    disparity = np.where(np.isfinite(disparity), disparity, np.nan).astype("<f4")
    height, width = disparity.shape
    with open(sys.argv[2], "wb") as out:
        out.write(np.array([width, height], dtype="<i4").tobytes())
        out.write(disparity.tobytes())
    return 0


if __name__ == "__main__":
    sys.exit(main())
