"""The report: every thesis table and figure, ours beside the thesis's, and verdicts."""
