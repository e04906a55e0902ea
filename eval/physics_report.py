"""Moved to :mod:`hexapod_env.eval.studies.physics_report` (this path works for one release, with a
warning)."""

from hexapod_env.eval._moved import forward

forward(__name__, "hexapod_env.eval.studies.physics_report")
