"""Training: SB3 PPO (``ppo``), Ray RLlib (``rllib``), single-file PPO (``ppo_vector``)."""
