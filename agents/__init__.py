"""Training, evaluation and baseline scripts for RotorGroundEffect-v0 (run with python -m agents.<name>)."""
