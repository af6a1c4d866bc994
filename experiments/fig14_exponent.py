"""The exponent of Eq. 14-15 as the paper fits it, shared by the tables of the validation scripts."""
import math


def exponent(xs, ys):
    """Slope of log(y - y0) against log(x - x0) over the points after the first (Eq. 14-15's Delta)."""
    pts = [(math.log(x - xs[0]), math.log(y - ys[0])) for x, y in zip(xs[1:], ys[1:]) if y > ys[0]]
    if len(pts) < 2:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts); my = sum(p[1] for p in pts) / len(pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sum((p[0] - mx) ** 2 for p in pts)
