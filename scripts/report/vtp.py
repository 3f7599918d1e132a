"""Minimal reader of the particle snapshots `VTK/particles_<step>.vtp` (docs/output.md): VTK XML
PolyData with the arrays either appended (raw or base64, UInt32/UInt64 headers, no
compression) or inline ascii. Reads the point coordinates and, when present, 'diameter'."""
import base64
import re

import numpy as np

from .errors import BadInput

_TYPES = {"Float32": "<f4", "Float64": "<f8", "Int32": "<i4", "Int64": "<i8",
          "UInt32": "<u4", "UInt64": "<u8", "UInt8": "<u1", "Int8": "<i1"}
_ATTR = re.compile(r'(\w+)="([^"]*)"')


def number_of_points(path):
    """NumberOfPoints of the first Piece, read from the XML head only."""
    head = _read(path)[:65536].decode("latin-1")
    m = re.search(r'<Piece\b[^>]*NumberOfPoints="(\d+)"', head)
    if not m:
        raise BadInput(f"{path}: expected a VTK PolyData <Piece NumberOfPoints=...>, found none")
    return int(m.group(1))


def read_particles(path):
    """Returns (points [n, 3], diameters [n] or None)."""
    arrays = read_point_arrays(path, ("diameter",))
    return arrays["Points"], arrays.get("diameter")


def read_point_arrays(path, names):
    """Returns {"Points": [n, 3]} plus each point-data array of `names` that the file holds,
    shaped [n] or [n, components], as float."""
    raw = _read(path)
    split = raw.find(b"<AppendedData")
    xml = raw[: split if split >= 0 else len(raw)].decode("latin-1")
    if "<VTKFile" not in xml or 'type="PolyData"' not in xml:
        raise BadInput(f"{path}: expected a VTK XML PolyData file")
    head = dict(_ATTR.findall(re.search(r"<VTKFile\b[^>]*>", xml).group(0)))
    if head.get("compressor"):
        raise BadInput(f"{path}: compressed VTK files are not supported (compressor="
                       f"{head['compressor']}); write them uncompressed")
    if head.get("byte_order", "LittleEndian") != "LittleEndian":
        raise BadInput(f"{path}: expected byte_order=\"LittleEndian\"")
    header_type = _TYPES.get(head.get("header_type", "UInt32"))
    n = number_of_points(path)
    appended = _appended_block(raw, split, path)

    arrays = {}
    points_section = re.search(r"<Points>(.*?)</Points>", xml, re.S)
    if not points_section:
        raise BadInput(f"{path}: expected a <Points> section")
    for m in re.finditer(r"<DataArray\b([^>]*?)(/>|>(.*?)</DataArray>)", xml, re.S):
        attrs = dict(_ATTR.findall(m.group(1)))
        is_points = points_section.start() <= m.start() < points_section.end()
        name = "Points" if is_points else attrs.get("Name", "")
        if name == "Points" or name in names:
            values = _decode(attrs, m.group(3), appended, header_type, path).astype(float)
            components = int(attrs.get("NumberOfComponents", "1"))
            if values.size != components * n:
                raise BadInput(f"{path}: '{name}' holds {values.size} values, expected "
                               f"{components} x {n}")
            arrays[name] = values.reshape(n, components) if components > 1 else values
    if "Points" not in arrays:
        raise BadInput(f"{path}: expected a DataArray inside <Points>")
    return arrays


def _read(path):
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise BadInput(f"{path}: cannot read: {e.strerror}") from e


def _appended_block(raw, split, path):
    if split < 0:
        return None
    tag_end = raw.find(b">", split)
    encoding = dict(_ATTR.findall(raw[split:tag_end].decode("latin-1"))).get("encoding", "raw")
    start = raw.find(b"_", tag_end)
    if tag_end < 0 or start < 0:
        raise BadInput(f"{path}: <AppendedData> without its '_' marker")
    return encoding, raw[start + 1:]


def _decode(attrs, inline, appended, header_type, path):
    dtype = _TYPES.get(attrs.get("type", ""))
    if dtype is None:
        raise BadInput(f"{path}: DataArray type '{attrs.get('type')}' is not supported")
    fmt = attrs.get("format", "ascii")
    if fmt == "ascii":
        try:
            return np.array((inline or "").split(), dtype=float)
        except ValueError:
            raise BadInput(f"{path}: non-numeric ascii DataArray '{attrs.get('Name')}'") from None
    if fmt != "appended" or appended is None or header_type is None:
        raise BadInput(f"{path}: DataArray format '{fmt}' is not supported (ascii or appended)")
    encoding, block = appended
    offset = int(attrs.get("offset", "0"))
    header_size = np.dtype(header_type).itemsize
    if encoding == "base64":
        # Each array is base64 of (header + data), concatenated; the offset counts encoded bytes.
        text = block.split(b"<", 1)[0].strip()[offset:]
        head = base64.b64decode(text[: 4 * ((header_size + 2) // 3)])
        nbytes = int(np.frombuffer(head[:header_size], dtype=header_type)[0])
        total = header_size + nbytes
        body = base64.b64decode(text[: 4 * ((total + 2) // 3)])[header_size:total]
    elif encoding == "raw":
        if offset + header_size > len(block):
            raise BadInput(f"{path}: appended offset {offset} lies past the end of the file")
        nbytes = int(np.frombuffer(block[offset:offset + header_size], dtype=header_type)[0])
        body = block[offset + header_size: offset + header_size + nbytes]
        if len(body) != nbytes:
            raise BadInput(f"{path}: appended array at offset {offset} is truncated")
    else:
        raise BadInput(f"{path}: AppendedData encoding '{encoding}' is not supported")
    return np.frombuffer(body, dtype=dtype)
