"""Figures of the paper from MLflow runs: runs -> one pandas DataFrame (a row per trial) -> one module per figure."""
