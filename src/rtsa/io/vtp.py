"""VTK XML PolyData (``.vtp``) surface meshes, as OpenSim ships its bone geometry.

Reads the points and the polygons (``Polys``: connectivity + offsets) of the file's first
``Piece``; triangles are kept, larger polygons fanned into triangles. Data arrays may be
``format="ascii"`` or ``format="binary"`` (base64, with the VTK header of block sizes; zlib
compressed when the file names ``compressor="vtkZLibDataCompressor"``, raw otherwise; header
integers ``UInt32`` or, with ``header_type="UInt64"``, ``UInt64``). ``format="appended"`` data
is refused with a message. Any problem raises :class:`rtsa.errors.InputDataError` naming the
file.
"""

from __future__ import annotations

import base64
import struct
import xml.etree.ElementTree as ET
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rtsa.errors import InputDataError

_DTYPES = {"Float32": "f4", "Float64": "f8", "Int8": "i1", "UInt8": "u1", "Int16": "i2", "UInt16": "u2",
           "Int32": "i4", "UInt32": "u4", "Int64": "i8", "UInt64": "u8"}


@dataclass(frozen=True)
class PolyData:
    path: str
    points: np.ndarray  # (n, 3) float64, in the file's units
    triangles: np.ndarray  # (m, 3) int64 vertex indices


def _binary(text: str, dtype: np.dtype, compressed: bool, header: str, path) -> np.ndarray:
    raw = base64.b64decode("".join(text.split()))
    hsize, hfmt = (8, "<Q") if header == "UInt64" else (4, "<I")
    if not compressed:
        (nbytes,) = struct.unpack(hfmt, raw[:hsize])
        return np.frombuffer(raw[hsize:hsize + nbytes], dtype=dtype)
    # compressed: [nblocks, block size, last block size, compressed sizes...] then the blocks;
    # VTK base64-encodes the header and the data separately, so decode the header first
    (nblocks,) = struct.unpack(hfmt, raw[:hsize])
    head_len = hsize * (3 + nblocks)
    head_b64 = 4 * ((head_len + 2) // 3)
    compact = "".join(text.split())
    head = base64.b64decode(compact[:head_b64])
    sizes = struct.unpack("<" + hfmt[1] * (3 + nblocks), head[:head_len])
    data = base64.b64decode(compact[head_b64:])
    if len(data) < sum(sizes[3:]):  # header and data encoded together
        data = raw[head_len:]
    out, pos = [], 0
    for size in sizes[3:]:
        try:
            out.append(zlib.decompress(data[pos:pos + size]))
        except zlib.error as exc:
            raise InputDataError(path, f"a zlib-compressed data array cannot be decompressed ({exc})") from None
        pos += size
    return np.frombuffer(b"".join(out), dtype=dtype)


def _array(el: ET.Element, root: ET.Element, path) -> np.ndarray:
    kind = el.get("type", "")
    if kind not in _DTYPES:
        raise InputDataError(path, f"DataArray of unsupported type {kind!r}")
    byte_order = "<" if root.get("byte_order", "LittleEndian") == "LittleEndian" else ">"
    dtype = np.dtype(byte_order + _DTYPES[kind])
    fmt = el.get("format", "ascii")
    if fmt == "ascii":
        return np.array((el.text or "").split(), dtype=dtype)
    if fmt == "binary":
        return _binary(el.text or "", dtype, root.get("compressor") == "vtkZLibDataCompressor",
                       root.get("header_type", "UInt32"), path)
    raise InputDataError(path, f"DataArray format {fmt!r} is not supported (ascii or binary only)")


def read_vtp(path) -> PolyData:
    """Points and triangles of a ``.vtp`` file (see the module doc)."""
    path = Path(path)
    if not path.is_file():
        raise InputDataError(path, "VTK PolyData file not found")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise InputDataError(path, f"not a readable VTK XML file ({exc})") from None
    if root.tag != "VTKFile" or root.get("type") != "PolyData":
        raise InputDataError(path, "not a VTK PolyData file (VTKFile type=\"PolyData\" expected)")
    piece = root.find("./PolyData/Piece")
    if piece is None:
        raise InputDataError(path, "VTK PolyData file has no Piece")
    pts_el = piece.find("./Points/DataArray")
    conn_el = piece.find("./Polys/DataArray[@Name='connectivity']")
    off_el = piece.find("./Polys/DataArray[@Name='offsets']")
    if pts_el is None or conn_el is None or off_el is None:
        raise InputDataError(path, "VTK PolyData file lacks Points or Polys (connectivity, offsets)")
    n_pts = int(piece.get("NumberOfPoints", -1))
    points = _array(pts_el, root, path).astype(np.float64)
    if n_pts < 0 or points.size != 3 * n_pts:
        raise InputDataError(path, f"Points hold {points.size} values, NumberOfPoints={n_pts} needs {3 * n_pts}")
    points = points.reshape(-1, 3)
    conn = _array(conn_el, root, path).astype(np.int64)
    offsets = _array(off_el, root, path).astype(np.int64)
    if len(offsets) != int(piece.get("NumberOfPolys", len(offsets))) or (len(offsets) and offsets[-1] != len(conn)):
        raise InputDataError(path, "Polys offsets do not match the connectivity array")
    if len(conn) and (conn.min() < 0 or conn.max() >= n_pts):
        raise InputDataError(path, "Polys refer to points that do not exist")
    starts = np.concatenate([[0], offsets[:-1]])
    sizes = offsets - starts
    tris = []
    if np.all(sizes == 3):
        tris = conn.reshape(-1, 3)
    else:
        for s, k in zip(starts, sizes):
            for j in range(1, k - 1):  # fan
                tris.append((conn[s], conn[s + j], conn[s + j + 1]))
        tris = np.array(tris, dtype=np.int64).reshape(-1, 3)
    if len(tris) == 0:
        raise InputDataError(path, "VTK PolyData file has no polygons")
    return PolyData(str(path), points, np.asarray(tris, dtype=np.int64))

