"""Moved to :mod:`hexapod_env.eval.studies.reproduce_paper` (this path works for one release,
warning)."""

from hexapod_env.eval._moved import forward

forward(__name__, "hexapod_env.eval.studies.reproduce_paper")
