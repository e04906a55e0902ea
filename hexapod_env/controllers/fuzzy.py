"""The fuzzy gain of the sliding-mode law (paper Sec. 5.2, Fig. 8-9, Table 5, Eq. 16-17).

Table 5 grades the gain from VS (very small) to VB (very big) over s in NB..PB (breaks at
-2, -1, 0, 1, 2) and s' in NB..PB (breaks at -10, 0, 10). The output is VS on the line
s = s'/10 and grows with the distance from it, which is the parabola of Eq. 17 as printed:

    K_fuzzy(s, s') = 2 (s'/10 - s)^2 + 50

(Fig. 9: s = 0, s' in [-20, 20] gives 50..58). The inputs are clipped to the universe of
discourse of Table 5 and Fig. 9 (|s| <= 3, |s'| <= 20), as a fuzzy controller's saturating
outer memberships do, so the gain stays in [50, 2 (2 + 3)^2 + 50 = 100].
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "FUZZY_GAIN_MIN",
    "LEVELS",
    "S_DOT_UNIVERSE",
    "S_UNIVERSE",
    "TABLE_5",
    "fuzzy_gain",
    "table_5_level",
]

S_UNIVERSE = 3.0  # |s| beyond the PB / NB break at 2 saturates
S_DOT_UNIVERSE = 20.0  # Fig. 9's range of s'
FUZZY_GAIN_MIN = 50.0  # the parabola's vertex, Eq. 16

LEVELS = ("VS", "S", "M", "B", "VB")  # Table 5's output grades, smallest first
# Table 5: rows s' = NB, N, Z, PS, PB; columns s = NB, NM, NS, Z, PS, PM, PB
TABLE_5 = (
    ("S", "VS", "S", "M", "B", "VB", "VB"),
    ("M", "S", "VS", "S", "M", "B", "VB"),
    ("B", "M", "S", "VS", "S", "M", "B"),
    ("VB", "B", "M", "S", "VS", "S", "M"),
    ("VB", "VB", "B", "M", "S", "VS", "S"),
)


def fuzzy_gain(s, s_dot):
    """K_fuzzy of Eq. 17 for each joint, clipped inputs; arrays broadcast, result in [50, 100]."""
    s = np.clip(np.asarray(s, dtype=float), -S_UNIVERSE, S_UNIVERSE)
    s_dot = np.clip(np.asarray(s_dot, dtype=float), -S_DOT_UNIVERSE, S_DOT_UNIVERSE)
    return 2.0 * (s_dot / 10.0 - s) ** 2 + FUZZY_GAIN_MIN


def table_5_level(s: float, s_dot: float) -> str:
    """The linguistic output of Table 5 for crisp inputs (for documentation and tests)."""
    # s: NB (< -2), NM [-2, -1), NS [-1, 0), Z (= 0), PS (0, 1], PM (1, 2], PB (> 2)
    if s == 0.0:
        col = 3
    elif s < 0.0:
        col = 0 if s < -2.0 else (1 if s < -1.0 else 2)
    else:
        col = 4 if s <= 1.0 else (5 if s <= 2.0 else 6)
    # s': NB (< -10), N [-10, 0), Z (= 0), PS (0, 10], PB (> 10)
    if s_dot == 0.0:
        row = 2
    elif s_dot < 0.0:
        row = 0 if s_dot < -10.0 else 1
    else:
        row = 3 if s_dot <= 10.0 else 4
    return TABLE_5[row][col]
