"""Evaluation: metrics, episodes, tables, plots and the evaluation command (installed as
hexapod_env.eval)."""

from hexapod_env.checkout_names import alias_checkout_package

alias_checkout_package(__name__)
