"""Notebook 11 (reproducing the paper): the exercises (none checked yet)."""

from __future__ import annotations

from curiousq.exercises.engine import Exercise

EXERCISES: list[Exercise] = []
