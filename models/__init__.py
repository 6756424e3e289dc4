"""Humanoid models and their YAML robot configs (installed as ``loco_drake.models``)."""
