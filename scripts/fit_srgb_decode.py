#!/usr/bin/python3
"""Fits the polynomial shaders/present.frag uses for the sRGB decode of a
byte q (c = q / 255 above the linear segment): least squares in relative
error over [0.04045, 1], coefficients rounded to float32, then checked for
every byte: the IEC 61966-2-1 encode of the float32 polynomial's value must
round back to q. Prints, per degree, whether every byte round-trips, the
worst distance of the encode from q (in steps; 0.5 would change the byte)
and the coefficients, lowest power first.

    /usr/bin/python3 scripts/fit_srgb_decode.py

Pure Python (no numpy).
"""
import struct


def f32(v):
    return struct.unpack("f", struct.pack("f", v))[0]


def decode(c):
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def encode(lin):
    return lin * 12.92 if lin <= 0.0031308 else 1.055 * max(lin, 0.0) ** (1 / 2.4) - 0.055


def solve(a, b):
    """Gauss-Jordan elimination with partial pivoting."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for i in range(n):
        p = max(range(i, n), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        for r in range(n):
            if r != i:
                f = m[r][i] / m[i][i]
                for k in range(i, n + 1):
                    m[r][k] -= f * m[i][k]
    return [m[i][n] / m[i][i] for i in range(n)]


def fit(degree, lo=0.04045, points=3000):
    """Normal equations of the fit weighted by 1 / decode(c)^2 (relative error)."""
    cs = [lo + (1 - lo) * i / (points - 1) for i in range(points)]
    a = [[0.0] * (degree + 1) for _ in range(degree + 1)]
    b = [0.0] * (degree + 1)
    for c in cs:
        w = 1 / decode(c) ** 2
        for i in range(degree + 1):
            b[i] += w * c**i * decode(c)
            for j in range(degree + 1):
                a[i][j] += w * c ** (i + j)
    return solve(a, b)


def main():
    for degree in (3, 4, 5, 6):
        coefficients = [f32(x) for x in fit(degree)]
        worst, every = 0.0, True
        for q in range(256):
            c = f32(q / 255)
            if c <= 0.04045:
                lin = f32(c / 12.92)
            else:
                lin = 0.0
                for k in reversed(coefficients):  # Horner, in float32 as the shader
                    lin = f32(f32(lin * c) + k)
            worst = max(worst, abs(encode(lin) * 255 - q))
            every = every and round(encode(lin) * 255) == q
        print(degree, "every byte" if every else "NOT every byte", "worst %.3f" % worst,
              " ".join("%.9g" % x for x in coefficients))


if __name__ == "__main__":
    main()
