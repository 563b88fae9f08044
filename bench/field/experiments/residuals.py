"""What flow_residuals.py and brick_motion.py measure a residual by."""
import numpy as np


def entropy(residual, e):
    """Order-0 entropy, bits a value, of the residual in bins of 2e (pred's quantisation)."""
    _, counts = np.unique(np.rint(residual / (2 * e)).astype(np.int64), return_counts=True)
    p = counts / residual.size
    return -(p * np.log2(p)).sum()


def space(field):
    """field minus the mean of its two x neighbours: a stand-in for pred's finest spatial level."""
    return field - 0.5 * (np.roll(field, 1, 2) + np.roll(field, -1, 2))
