"""Helpers shared by the tests, the benchmark and the thumbnail renderer."""
