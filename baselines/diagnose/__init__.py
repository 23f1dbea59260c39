"""Diagnostics: where a return comes from (``reward_terms``), what noise costs."""
