"""hexapod-gym's baselines: training, evaluation, diagnostics and benchmarks, grouped by job.

Run a tool from the repository's root as ``python -m baselines.<job>.<tool>`` (the
index: ``baselines/README.md``). Shared by every job: :mod:`baselines.config` (the
training-config schema), :mod:`baselines.rollout` (the rollout and its episode
statistics) and :mod:`baselines.references` (the scripted references).
"""
