"""Training: Stable-Baselines3 runs, Ray Tune sweeps, gain searches (installed as
hexapod_env.train)."""

from hexapod_env.checkout_names import alias_checkout_package

alias_checkout_package(__name__)
