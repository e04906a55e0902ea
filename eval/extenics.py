"""Moved to :mod:`eval.studies.extenics` (this path works for one release, with a warning)."""

from eval._moved import forward

forward(__name__, "eval.studies.extenics")
