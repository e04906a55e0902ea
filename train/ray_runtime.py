"""Starting Ray for this project: a runtime it starts itself stays on this machine.

Every Ray runtime the project starts goes through :func:`start_ray` (``hexapod_env.train.sweep``,
``hexapod_env.eval.bench``; ``tests/test_sweep.py`` checks that no other module calls ``ray.init``).

* **Attaching** to a running cluster (an ``address``, or ``RAY_ADDRESS`` in the environment, which
  ``ray.init`` follows) changes nothing in the environment: the cluster keeps its own settings.
* **Starting a local runtime** sets, unless the user has set them already (an explicit value
  wins, so ``RAY_USAGE_STATS_ENABLED=1`` turns the usage stats back on):

  - ``RAY_USAGE_STATS_ENABLED=0``: Ray's usage-stats report is on by default; while it gathers
    the report, it asks the cloud metadata address ``169.254.169.254`` which cloud it runs on,
    from the machine's external interface. A sweep on one machine has no business doing that.
  - ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``: Ray binds 127.0.0.1 for all its sockets instead
    of the external interface. Ray reads it once, when it is first imported in a process, so
    :func:`local_runtime_environment` must run before ``import ray``
    (``hexapod_env.train.sweep.main`` calls it first); if Ray was imported earlier with it unset,
    :func:`start_ray` warns that the runtime will listen on the external interface. Never set it on
    a real cluster: the nodes must reach each other.

Both are inherited by the processes the runtime spawns (GCS, raylet, dashboard agent, workers).
"""

from __future__ import annotations

import os
import sys
import warnings

__all__ = ["LOCAL_RUNTIME_ENV", "attaches", "local_runtime_environment", "start_ray"]

# what a local runtime of this project runs with (see the module docstring)
LOCAL_RUNTIME_ENV = {
    "RAY_USAGE_STATS_ENABLED": "0",
    "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0",
}


def attaches(address: str | None) -> bool:
    """True if ``ray.init(address=address)`` attaches to a running cluster instead of starting
    a local runtime (an address given, or ``RAY_ADDRESS`` set)."""
    return bool(address) or bool(os.environ.get("RAY_ADDRESS"))


def local_runtime_environment(address: str | None = None) -> dict[str, str]:
    """Put :data:`LOCAL_RUNTIME_ENV` into ``os.environ`` where unset, unless ``address``
    attaches to a cluster; returns the entries this call set (empty when attaching)."""
    if attaches(address):
        return {}
    added = {k: v for k, v in LOCAL_RUNTIME_ENV.items() if k not in os.environ}
    os.environ.update(added)
    return added


def start_ray(address: str | None = None, **init_kwargs) -> bool:
    """Start a local Ray runtime (loopback, no usage stats) or attach to ``address``.

    Args:
        address: a running cluster (``"auto"`` or ``host:port``); None starts a local runtime
            (or attaches to ``RAY_ADDRESS`` when that is set, as ``ray.init`` does).
        init_kwargs: passed on to ``ray.init`` (``num_cpus``, ``log_to_driver``, ...).

    Returns:
        True if this call started or attached Ray (the caller shuts it down), False if Ray was
        already initialised in this process (then nothing is changed).
    """
    local = not attaches(address)
    if local:
        local_runtime_environment()
    imported_before = "ray" in sys.modules
    import ray

    if ray.is_initialized():
        return False
    init_kwargs.setdefault("include_dashboard", False)
    if local:
        from ray._private import ray_constants

        if (
            imported_before
            and ray_constants.ENABLE_RAY_CLUSTER
            and (os.environ.get("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER") == "0")
        ):
            warnings.warn(
                "Ray was imported before RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 was set: this "
                "local runtime listens on the external interface; set it before Ray's first "
                "import (or call hexapod_env.train.ray_runtime.local_runtime_environment() first)",
                RuntimeWarning,
                stacklevel=2,
            )
        ray.init(**init_kwargs)
    else:
        init_kwargs.setdefault("log_to_driver", True)
        ray.init(address=address, **init_kwargs)
    return True
