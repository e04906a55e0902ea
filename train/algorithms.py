"""The Stable-Baselines3 algorithms the training runs use, by their CLI names.

Kept for existing imports: the definitions live in :mod:`hexapod_env.baselines.models`, below both
:mod:`train` and :mod:`eval`.
"""

from hexapod_env.baselines.models import ALGORITHMS, OFF_POLICY

__all__ = ["ALGORITHMS", "OFF_POLICY"]
