"""Old module paths of moved modules: each works for one release, with a deprecation warning.

An old path is a three-line module that calls :func:`forward`: imported, it *is* the new module
(one module object under two names, never two copies); run with ``python -m``, it runs the new
module as the script.
"""

from __future__ import annotations

import importlib
import runpy
import sys
import warnings

__all__ = ["forward"]


def forward(old: str, new: str) -> None:
    """Make the module being imported as ``old`` the module ``new`` (or run ``new`` as
    ``__main__`` when ``old`` is run as a script), with a warning that names the new path."""
    if old == "__main__":
        warnings.warn(
            f"this command moved to 'python -m {new}'; the old path works for one release",
            FutureWarning,
            stacklevel=2,
        )
        runpy.run_module(new, run_name="__main__", alter_sys=True)
        return
    warnings.warn(
        f"{old} moved to {new}; import it from there (the old path works for one release)",
        DeprecationWarning,
        stacklevel=3,
    )
    sys.modules[old] = importlib.import_module(new)
