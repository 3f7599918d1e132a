"""Particle positions by id from a burden snapshot, without numpy (the MPI tests' python may
lack it)."""
import re
import struct


def read_positions(path):
    """{id: (x, y, z)} from a burden particle snapshot (VTK XML PolyData, raw appended data
    with UInt64 block headers, as dem/io/vtk_writer writes it)."""
    raw = open(path, "rb").read()
    split = raw.find(b"<AppendedData")
    xml = raw[:split].decode("latin-1")
    start = raw.index(b"_", raw.index(b">", split)) + 1
    n = int(re.search(r'NumberOfPoints="(\d+)"', xml).group(1))

    def block(name, fmt):
        m = re.search(r'<DataArray type="\w+" Name="' + name + r'"[^>]*offset="(\d+)"', xml)
        at = start + int(m.group(1))
        size = struct.unpack_from("<Q", raw, at)[0]
        count = size // struct.calcsize(fmt)
        return struct.unpack_from("<" + fmt * count, raw, at + 8)

    ids = block("id", "Q")
    points = block("Points", "d")
    assert len(ids) == n and len(points) == 3 * n, path
    return {ids[k]: points[3 * k:3 * k + 3] for k in range(n)}
