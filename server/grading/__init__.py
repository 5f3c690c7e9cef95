"""Grading: submissions rendered in headless Chromium, compared with FLIP, and the queue that feeds the graders."""
