"""Moved to :mod:`eval.studies.render_walk` (this path works for one release, with a warning)."""

from eval._moved import forward

forward(__name__, "eval.studies.render_walk")
