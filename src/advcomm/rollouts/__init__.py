"""Evaluation rollouts of saved policies: the data every analysis stage reads."""
