"""Benchmarks: the Python faces (``faces``), the peers (``peers``), PPO and RLlib throughput."""
