"""Moved to :mod:`eval.studies.reproduce_paper` (this path works for one release, warning)."""

from eval._moved import forward

forward(__name__, "eval.studies.reproduce_paper")
