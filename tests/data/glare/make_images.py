#!/usr/bin/env python3
"""Write the synthetic test pictures for tests/glare.rs (RADIANCE RGBE, run-length
encoded, grey pixels). Needs numpy. Run from this directory:  python3 make_images.py

Luminances are in cd/m2; a grey pixel of value v has radiance v/179 in each channel.
Rows are listed from the top of the picture, as in the file.
"""
import numpy as np

FISHEYE = "-vta -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180 -vo 0 -va 0 -vs 0 -vl 0"


def rgbe_bytes(lum):
    """Grey RGBE quadruples (h, w, 4) for luminances (h, w)."""
    v = np.asarray(lum, dtype=np.float64) / 179.0
    out = np.zeros(v.shape + (4,), dtype=np.uint8)
    nz = v > 1e-32
    m, e = np.frexp(v[nz])  # v = m * 2**e, m in [0.5, 1)
    mant = np.floor(m * 256.0).astype(np.int64).clip(0, 255).astype(np.uint8)
    for c in range(3):
        out[..., c][nz] = mant
    out[..., 3][nz] = (e + 128).astype(np.uint8)
    return out


def rle_channel(b):
    """RADIANCE new-style run-length encoding of one channel of a scanline."""
    out = bytearray()
    n, i = len(b), 0
    while i < n:
        # find the next run of at least 4 equal bytes
        j = i
        while j < n:
            k = j + 1
            while k < n and k - j < 127 and b[k] == b[j]:
                k += 1
            if k - j >= 4:
                break
            j = k
        # literal bytes before the run
        while i < j:
            c = min(128, j - i)
            out.append(c)
            out.extend(b[i:i + c])
            i += c
        if j < n:
            k = j + 1
            while k < n and k - j < 127 and b[k] == b[j]:
                k += 1
            out.append(128 + k - j)
            out.append(b[j])
            i = k
    return bytes(out)


def write_hdr(path, lum, view):
    lum = np.asarray(lum, dtype=np.float64)
    h, w = lum.shape
    q = rgbe_bytes(lum)
    with open(path, "wb") as fp:
        fp.write(b"#?RADIANCE\n")
        fp.write(b"CAPDATE= synthetic test image (tests/data/glare/make_images.py)\n")
        fp.write(("VIEW= " + view + "\n").encode())
        fp.write(b"FORMAT=32-bit_rle_rgbe\n\n")
        fp.write(("-Y %d +X %d\n" % (h, w)).encode())
        for row in q:
            fp.write(bytes([2, 2, w >> 8, w & 255]))
            for c in range(4):
                fp.write(rle_channel(row[:, c].tobytes()))


def disc(img, cx, cy, r, value):
    h, w = img.shape
    yy, xx = np.mgrid[0:h, 0:w]
    img[(xx + 0.5 - cx) ** 2 + (yy + 0.5 - cy) ** 2 < r * r] = value


def main():
    n = 256
    # one bright disc above and right of the line of sight
    a = np.full((n, n), 100.0)
    disc(a, 150.3, 100.7, 12.0, 5000.0)
    write_hdr("disc.hdr", a, FISHEYE)

    # two sources: one above, one below the line of sight (both position-index models)
    a = np.full((n, n), 80.0)
    disc(a, 128.4, 70.2, 10.0, 8000.0)
    disc(a, 90.6, 190.3, 14.0, 4000.0)
    disc(a, 200.2, 150.8, 6.0, 3000.0)
    write_hdr("two.hdr", a, FISHEYE)
    # the same scene seen through a hemispherical (orthographic) fisheye
    write_hdr("two_vth.hdr", a, FISHEYE.replace("-vta", "-vth"))

    # a window with cores above the 50 000 cd/m2 peak level
    a = np.full((n, n), 150.0)
    a[80:131, 60:111] = 6000.0
    a[100:104, 80:84] = 200000.0
    a[120:122, 62:65] = 90000.0
    disc(a, 190.5, 60.5, 8.0, 4000.0)
    disc(a, 190.5, 60.5, 2.0, 1.2e6)
    write_hdr("peak.hdr", a, FISHEYE)

    # patches just below and above the 2000 cd/m2 threshold
    a = np.full((n, n), 300.0)
    a[90:110, 60:90] = 1500.0
    a[90:110, 160:190] = 2500.0
    write_hdr("threshold.hdr", a, FISHEYE)

    # a dim scene (E_v well below 1000 lux)
    a = np.full((n, n), 20.0)
    disc(a, 110.5, 115.5, 5.0, 3000.0)
    write_hdr("dim.hdr", a, FISHEYE)

    # a sun-like source of a few pixels at 1e9 cd/m2 beside a 10 cd/m2 background
    a = np.full((n, n), 10.0)
    a[60:63, 170:173] = 1.0e9
    a[150:200, 30:70] = 3000.0
    write_hdr("sun.hdr", a, FISHEYE)

    # a wide picture (more columns than rows), peaks near the right edge
    w, h = 256, 160
    a = np.full((h, w), 120.0)
    a[40:90, 180:250] = 7000.0
    a[60:64, 240:246] = 150000.0
    disc(a, 60.5, 100.5, 9.0, 2600.0)
    write_hdr("wide.hdr", a, FISHEYE.replace("-vv 180", "-vv 112.5"))

    # a perspective view with a window and a reflection
    w, h = 256, 200
    a = np.full((h, w), 90.0)
    a[30:120, 40:150] = 4000.0
    a[60:66, 90:96] = 80000.0
    disc(a, 200.5, 160.5, 10.0, 2200.0)
    write_hdr("persp.hdr", a, "-vtv -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 90 -vv 70 -vo 0 -va 0 -vs 0 -vl 0")


if __name__ == "__main__":
    main()
