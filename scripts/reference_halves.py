"""What a reference made of independent runs reports (scripts/*_reference.py):
the runs split into half A (odd seeds) and half B (even seeds), their
run-weighted mean as the reference, and the residual noise of that mean
measured from the halves. With n_A and n_B runs the mean has noise variance
s2 / (n_A + n_B) and A - B has s2 (1 / n_A + 1 / n_B), so
RMSE(mean) = RMSE(A - B) sqrt((1 / (n_A + n_B)) / (1 / n_A + 1 / n_B))
(= RMSE(A - B) / 2 when the halves are equal). Only numpy: each peer's
Python has its own EXR reader."""
import numpy as np


def rmse(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)))


def srgb8(img):
    """8-bit sRGB, clamped at 1."""
    x = np.clip(img, 0.0, 1.0)
    x = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return (x * 255 + 0.5).astype(np.uint8)


def combine_runs(images):
    """images[i] is the run of seed i + 1. Returns (reference, summary), the
    summary's keys as reference.json has them."""
    half_a, half_b = images[0::2], images[1::2]
    n_a, n_b = len(half_a), len(half_b)
    if n_a == 0 or n_b == 0:
        raise SystemExit("a reference needs at least two runs (one per half)")
    ia, ib = sum(half_a) / n_a, sum(half_b) / n_b
    ref = (n_a * ia + n_b * ib) / (n_a + n_b)
    noise_factor = ((1 / (n_a + n_b)) / (1 / n_a + 1 / n_b)) ** 0.5
    between = rmse(ia, ib)
    return ref, {"runs_per_half": [n_a, n_b], "rmse_between_halves": between,
                 "residual_rmse": between * noise_factor, "mean_rgb": [float(x) for x in ref.mean(axis=(0, 1))]}
