"""LightningModules (training logic only) and their helpers."""
