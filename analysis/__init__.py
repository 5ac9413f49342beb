"""Figures and verdicts of the paper from MLflow runs or their export (results/): runs -> one pandas DataFrame (a row
per trial, with its per-episode rewards) -> one module per figure; analysis.stats / verdicts / power for the verdicts."""
