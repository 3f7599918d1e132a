"""The animation of `burden render --all` from the frames scene.py saved: an MP4 through
ffmpeg, or, where ffmpeg is missing, an animated PNG (APNG) written here from the frames' own
compressed data (no imaging library needed; browsers and most viewers play it)."""
import os
import shutil
import struct
import subprocess
import zlib

FRAMES_PER_S = 8
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def encode(frames, out_stem):
    """Writes out_stem.mp4 (ffmpeg) or out_stem_animation.png (APNG); returns the path."""
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg:
        path = out_stem + ".mp4"
        pattern = os.path.join(os.path.dirname(frames[0]), "frame_%04d.png")
        # yuv420p plays everywhere, and needs even sizes.
        subprocess.run([ffmpeg, "-y", "-loglevel", "error", "-framerate", str(FRAMES_PER_S),
                        "-i", pattern, "-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2",
                        "-c:v", "libx264", "-pix_fmt", "yuv420p", path], check=True)
        return path
    path = out_stem + "_animation.png"
    write_apng(frames, path, FRAMES_PER_S)
    return path


def _chunks(data):
    pos = len(PNG_SIGNATURE)
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        yield kind, data[pos + 8:pos + 8 + length]
        pos += 12 + length


def _chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + \
        struct.pack(">I", zlib.crc32(kind + body) & 0xffffffff)


def write_apng(frames, path, frames_per_s):
    """APNG of PNG files of one size and colour type: IHDR of the first, acTL, then per frame
    an fcTL and its image data (IDAT for the first frame, fdAT after)."""
    header, sequence, body = None, 0, []
    for k, frame in enumerate(frames):
        with open(frame, "rb") as f:
            data = f.read()
        if not data.startswith(PNG_SIGNATURE):
            raise ValueError(f"{frame}: not a PNG")
        chunks = list(_chunks(data))
        ihdr = next(b for kind, b in chunks if kind == b"IHDR")
        if header is None:
            header = ihdr
        elif ihdr != header:
            raise ValueError(f"{frame}: size or colour type differs from {frames[0]}")
        width, height = struct.unpack(">II", ihdr[:8])
        body.append(_chunk(b"fcTL", struct.pack(">IIIIIHHBB", sequence, width, height, 0, 0,
                                                1, frames_per_s, 0, 0)))
        sequence += 1
        for kind, b in chunks:
            if kind != b"IDAT":
                continue
            if k == 0:
                body.append(_chunk(b"IDAT", b))
            else:
                body.append(_chunk(b"fdAT", struct.pack(">I", sequence) + b))
                sequence += 1
    with open(path, "wb") as f:
        f.write(PNG_SIGNATURE + _chunk(b"IHDR", header) +
                _chunk(b"acTL", struct.pack(">II", len(frames), 0)) + b"".join(body) +
                _chunk(b"IEND", b""))


def frame_count(path):
    """Frames of an APNG (its acTL), 1 for a plain PNG."""
    with open(path, "rb") as f:
        data = f.read()
    for kind, b in _chunks(data):
        if kind == b"acTL":
            return struct.unpack(">I", b[:4])[0]
    return 1
