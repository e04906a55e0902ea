"""Moved to :mod:`hexapod_env.eval.studies.render_walk` (this path works for one release, with a
warning)."""

from hexapod_env.eval._moved import forward

forward(__name__, "hexapod_env.eval.studies.render_walk")
