"""Paths and image helpers shared by the tests: the repository root (worlds/, examples/python/,
scripts/), and the PNG and GIF readers with the golden images' tolerance that compare the
package's pictures with the command line's."""

import os
import pathlib
import shutil
import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "examples" / "python"))
sys.path.insert(0, str(ROOT / "scripts"))

@pytest.fixture(scope="session")
def x_display():
    """An X display (Xvfb's, for the whole session) for the tests that open windows. CI installs
    xvfb and xauth, as for the viewer's window tests; without Xvfb these tests fail."""
    xvfb = shutil.which("Xvfb")
    assert xvfb, "Xvfb is missing: install the apt packages `xvfb xauth` (CI must)"
    read, write = os.pipe()
    server = subprocess.Popen([xvfb, "-displayfd", str(write), "-screen", "0", "1024x768x24",
                               "-nolisten", "tcp"], pass_fds=(write,),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    number = b""
    while not number.endswith(b"\n"):
        chunk = os.read(read, 16)
        if not chunk:
            break
        number += chunk
    os.close(read)
    assert number.strip(), "Xvfb did not start"
    yield f":{number.decode().strip()}"
    server.terminate()
    server.wait(10)


#: Two drawings of the same frame by the same renderer on the same adapter agree within the
#: golden images' tolerance: the mean of |difference| per channel below 1 level of 255.
GOLDEN_LEVELS = 1.0


def mean_level_difference(a, b):
    """The mean of |a - b| over every pixel and channel, in levels of 255."""
    assert a.shape == b.shape, (a.shape, b.shape)
    return float(np.mean(np.abs(a.astype(int) - b.astype(int))))


def read_png_rgb(path):
    """An 8-bit RGBA or RGB PNG (as the renderer writes them) as an (H, W, 3) array."""
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks = 8, {}
    idat = b""
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IDAT":
            idat += body
        else:
            chunks[kind] = body
        pos += 12 + n
    w, h, depth, color = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
    assert depth == 8 and color in (2, 6)
    bpp = 4 if color == 6 else 3
    raw = zlib.decompress(idat)
    stride = w * bpp
    out = np.zeros((h, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)], np.uint8)
        line = line.astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        for x in range(stride):
            a = cur[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (line[x] + p) & 0xFF
        out[y] = cur
        prev = cur
    return out.reshape(h, w, bpp)[:, :, :3]


def _lzw_decode(data, min_code_size):
    """The colour indices of one GIF image's LZW data."""
    clear, end = 1 << min_code_size, (1 << min_code_size) + 1
    table = [bytes([i]) for i in range(clear)] + [b"", b""]
    size = min_code_size + 1
    out = bytearray()
    prev = None
    acc = bits = i = 0
    while True:
        while bits < size and i < len(data):
            acc |= data[i] << bits
            bits += 8
            i += 1
        if bits < size:
            break
        code = acc & ((1 << size) - 1)
        acc >>= size
        bits -= size
        if code == clear:
            table = table[:clear + 2]
            size = min_code_size + 1
            prev = None
            continue
        if code == end:
            break
        if code < len(table):
            entry = table[code]
            if prev is not None:
                table.append(prev + entry[:1])
        else:
            entry = prev + prev[:1]
            table.append(entry)
        out += entry
        prev = entry
        if len(table) == (1 << size) and size < 12:
            size += 1
    return bytes(out)


def in_gif_palette(rgb, palette):
    """`rgb` with each pixel put in the renderer's GIF palette as its writer puts it: the
    palette colour nearest the middle of the pixel's 5-bit cell (the first of equals), the
    transparent last entry left out. So a frame drawn live can be compared with a GIF's."""
    colours, inverse = np.unique(rgb.reshape(-1, 3), axis=0, return_inverse=True)
    centres = (colours | 4).astype(int)
    choices = palette[:-1].astype(int)
    distances = ((centres[:, None, :] - choices[None, :, :]) ** 2).sum(axis=2)
    mapped = choices[distances.argmin(axis=1)].astype(np.uint8)
    return mapped[inverse.reshape(-1)].reshape(rgb.shape)


def read_gif_frames(path):
    """Every frame of an animated GIF as the viewer shows it, each an (H, W, 3) array (the
    images composited in order, transparent pixels keeping the frame before: the renderer's
    GIFs keep each frame and store only what changed), and the global palette."""
    d = pathlib.Path(path).read_bytes()
    assert d[:6] in (b"GIF87a", b"GIF89a")
    w, h, flags = struct.unpack("<HHB", d[6:11])
    pos = 13
    palette = None
    if flags & 0x80:
        n = 2 << (flags & 7)
        palette = np.frombuffer(d[pos:pos + 3 * n], np.uint8).reshape(n, 3)
        pos += 3 * n
    canvas = np.zeros((h, w, 3), np.uint8)
    frames = []
    transparent = None

    def sub_blocks(pos):
        data = bytearray()
        while d[pos]:
            data += d[pos + 1:pos + 1 + d[pos]]
            pos += 1 + d[pos]
        return bytes(data), pos + 1

    while True:
        kind = d[pos]
        pos += 1
        if kind == 0x3B:
            return frames, palette
        if kind == 0x21:
            label = d[pos]
            body, pos = sub_blocks(pos + 1)
            if label == 0xF9:
                assert (body[0] >> 2) & 7 in (0, 1), "only 'keep' disposal is composited here"
                transparent = body[3] if body[0] & 1 else None
            continue
        assert kind == 0x2C, f"unknown GIF block {kind:#x} at {pos - 1}"
        x, y, fw, fh, f = struct.unpack("<HHHHB", d[pos:pos + 9])
        pos += 9
        table = palette
        if f & 0x80:
            n = 2 << (f & 7)
            table = np.frombuffer(d[pos:pos + 3 * n], np.uint8).reshape(n, 3)
            pos += 3 * n
        assert not f & 0x40, "interlaced GIFs are not read here"
        min_code_size = d[pos]
        data, pos = sub_blocks(pos + 1)
        index = np.frombuffer(_lzw_decode(data, min_code_size)[:fw * fh], np.uint8)
        index = index.reshape(fh, fw)
        region = canvas[y:y + fh, x:x + fw]
        shown = index != transparent if transparent is not None else np.ones_like(index, bool)
        region[shown] = table[index[shown]]
        frames.append(canvas.copy())
        transparent = None
