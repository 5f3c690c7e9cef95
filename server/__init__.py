"""Realismo visual: the FastAPI side of the site."""
