"""Bundled robot models and case-study scenarios (package://drakerelax/...)."""
