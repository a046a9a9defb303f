"""Numbers the thesis tables report, computed from message logs and detector scores."""
