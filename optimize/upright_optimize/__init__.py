"""Optuna parameter search for upright's stand-up motions (see README, "Optimizer")."""

__version__ = "0.1.0"
