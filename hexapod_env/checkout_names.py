"""The tools' short names in a checkout: ``eval``, ``train`` and ``baselines`` as the installed
``hexapod_env.eval``, ``hexapod_env.train`` and ``hexapod_env.baselines``.

The repo's top-level folders ``eval/``, ``train/`` and ``baselines/`` are installed under the
project's namespace (``pyproject.toml`` maps them), so ``pip install`` puts no generic top-level
package in site-packages. In a checkout, Python still finds the folders under their short names
from the working directory (``python -m eval.evaluate``); each folder's ``__init__`` then calls
:func:`alias_checkout_package`, which makes the short name *the same module objects* as the
namespaced one: ``eval.metrics is hexapod_env.eval.metrics``, never two copies in one process.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from collections.abc import Sequence
from pathlib import Path
from types import CodeType, ModuleType

__all__ = ["NAMESPACE", "SHORT_NAMES", "alias_checkout_package", "find_tool_packages_in_checkout"]

NAMESPACE = "hexapod_env"
SHORT_NAMES = ("eval", "train", "baselines")


class _AliasLoader(importlib.abc.Loader):
    """Loads ``<short>.x`` as the module ``hexapod_env.<short>.x`` (the same object)."""

    def __init__(self, target: str, target_loader: importlib.abc.InspectLoader) -> None:
        self.target = target
        self.target_loader = target_loader

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        return importlib.import_module(self.target)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the target module ran when it was imported."""

    def get_code(self, fullname: str) -> CodeType | None:  # for ``python -m <short>.x``
        return self.target_loader.get_code(self.target)

    def is_package(self, fullname: str) -> bool:
        return bool(self.target_loader.is_package(self.target))

    def get_source(self, fullname: str) -> str | None:
        return self.target_loader.get_source(self.target)


class _AliasFinder(importlib.abc.MetaPathFinder):
    """Finds ``<short>.x`` for the short names aliased so far."""

    def __init__(self) -> None:
        self.short_names: set[str] = set()

    def find_spec(
        self,
        fullname: str,
        path: Sequence[str] | None = None,
        target: ModuleType | None = None,
    ) -> importlib.machinery.ModuleSpec | None:
        short = fullname.partition(".")[0]
        if short not in self.short_names or fullname == short:
            return None
        real = f"{NAMESPACE}.{fullname}"
        real_spec = importlib.util.find_spec(real)
        if real_spec is None or not isinstance(real_spec.loader, importlib.abc.InspectLoader):
            return None
        spec = importlib.util.spec_from_loader(
            fullname,
            _AliasLoader(real, real_spec.loader),
            origin=real_spec.origin,
            is_package=real_spec.submodule_search_locations is not None,
        )
        if spec is not None and real_spec.submodule_search_locations is not None:
            spec.submodule_search_locations = list(real_spec.submodule_search_locations)
        return spec


_FINDER = _AliasFinder()


def alias_checkout_package(name: str) -> None:
    """Called by a tool package's ``__init__`` under its ``name``: when that is the short name
    (a checkout's folder found from the working directory), make it the namespaced package."""
    if name not in SHORT_NAMES:
        return
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)
    _FINDER.short_names.add(name)
    sys.modules[name] = importlib.import_module(f"{NAMESPACE}.{name}")


class _CheckoutToolFinder(importlib.abc.MetaPathFinder):
    """Finds ``hexapod_env.<short>`` in the checkout's ``<short>/`` folder, for the one case no
    installed finder covers: ``hexapod_env`` imported from a checkout (the working directory, or
    ``PYTHONPATH``) while the install is a plain, non-editable one (or none). Consulted last, so
    an installed or editable ``hexapod_env.<short>`` always wins."""

    def __init__(self, root: Path) -> None:
        self.root = root

    def find_spec(
        self,
        fullname: str,
        path: Sequence[str] | None = None,
        target: ModuleType | None = None,
    ) -> importlib.machinery.ModuleSpec | None:
        package, _, short = fullname.rpartition(".")
        if package != NAMESPACE or short not in SHORT_NAMES:
            return None
        init = self.root / short / "__init__.py"
        if not init.is_file():
            return None
        return importlib.util.spec_from_file_location(
            fullname, init, submodule_search_locations=[str(init.parent)]
        )


def find_tool_packages_in_checkout(package_file: str) -> None:
    """Called by ``hexapod_env/__init__.py`` with its ``__file__``: when the package is a
    checkout's folder (its siblings ``eval/``, ``train/``, ``baselines/`` beside it), let
    ``hexapod_env.eval`` & co. resolve to those folders if nothing installed provides them."""
    root = Path(package_file).resolve().parent.parent
    if not all((root / short / "__init__.py").is_file() for short in SHORT_NAMES):
        return  # an installed package: its tool packages are inside it
    if not any(isinstance(f, _CheckoutToolFinder) for f in sys.meta_path):
        sys.meta_path.append(_CheckoutToolFinder(root))
