"""Evaluation: policies against the gait (``policy``), the paper's plan (``gait``), MPC, frames."""
