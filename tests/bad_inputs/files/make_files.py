"""Writes the binary inputs of the bad-input catalogue (../catalogue.json).

Run from this folder: python3 make_files.py (scipy 1.17.1, numpy 2.4.6, Python 3.11).
Every value is synthetic. Each file is broken in one named way:

  wrong-variables.mat  a valid MAT v5 file whose only variable is `foo` (3x4 doubles):
                       none of the layouts the importer reads (demos / data / dt)
  demos-not-cell.mat   `demos` is a plain 2x5 double matrix instead of a cell of structs
  pos-wrong-shape.mat  `demos` is a 1x1 cell holding a struct whose `pos` is 1x5 (one row,
                       where 2xT or 3xT positions are expected)
  truncated.mat        a valid 2-demo PbDlib-style file (`demos{i}.pos` 2x6), cut after
                       its first 200 bytes (inside the first variable)
  corrupted.mat        the same file saved zlib-compressed, with 16 bytes of its compressed
                       stream (from byte 150 on) overwritten by 0xAA
  v73.mat              the 128-byte header text of a MATLAB 7.3 (HDF5) file and nothing else
"""
import io

import numpy as np
import scipy.io


def demos_cell():
    cell = np.empty((1, 2), dtype=object)
    for d in range(2):
        k = np.arange(6, dtype=float)
        cell[0, d] = {"pos": np.vstack([0.25 * k - d, k * k / 8 + 0.5 * d])}
    return cell


def save(name, variables, compress=False):
    scipy.io.savemat(name, variables, do_compression=compress)


save("wrong-variables.mat", {"foo": np.arange(12, dtype=float).reshape(3, 4)})
save("demos-not-cell.mat", {"demos": np.arange(10, dtype=float).reshape(2, 5)})
one = np.empty((1, 1), dtype=object)
one[0, 0] = {"pos": np.arange(5, dtype=float).reshape(1, 5)}
save("pos-wrong-shape.mat", {"demos": one})

buf = io.BytesIO()
scipy.io.savemat(buf, {"demos": demos_cell()}, do_compression=False)
open("truncated.mat", "wb").write(buf.getvalue()[:200])

buf = io.BytesIO()
scipy.io.savemat(buf, {"demos": demos_cell()}, do_compression=True)
data = bytearray(buf.getvalue())
data[150:166] = b"\xaa" * 16
open("corrupted.mat", "wb").write(bytes(data))

header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Jan  1 00:00:00 2024 HDF5 schema 1.00 ."
header = header.ljust(116, b" ") + b"\0" * 8 + b"\x00\x02IM"
open("v73.mat", "wb").write(header)
