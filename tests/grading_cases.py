"""What an oracle test of an exercise's solution draws: the exercise's listed
configurations at its grading size, and two of its hidden draws at their drawn sizes."""

from __future__ import annotations

from server.exercises.exercise import Exercise


def grading_cases(exercise: Exercise) -> list[tuple[dict, tuple[int, int]]]:
    hidden = [exercise.hidden_draw(f"oracle:{seed}") for seed in (1, 2)]
    return [*((config, exercise.size) for config in exercise.configs), *hidden]
