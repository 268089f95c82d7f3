"""The deterministic training and held-out test sets of both categories (paper §V).

Training: 16 spray bottles and 8 watering cans (shape space, perception network). Test: three
per category named like the paper's (spray: white, blue, pink; can: dark_green, light_green,
yellow). Test parameters are drawn first; training parameters are rejection-sampled so that
every training instance is at least ``MIN_NORMALISED_DISTANCE`` from every test instance in
the unit cube of the continuous parameters (each range mapped to [0, 1]).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.objects import spray_bottle, watering_can

MIN_NORMALISED_DISTANCE = 0.9
TRAIN_SEED, TEST_SEED = 2019, 623
N_TRAIN = {"spray_bottle": 16, "watering_can": 8}
TEST_COLOURS: dict[str, dict[str, tuple[float, float, float, float]]] = {
    "spray_bottle": {"white": (0.93, 0.93, 0.9, 1.0), "blue": (0.15, 0.35, 0.85, 1.0),
                     "pink": (0.95, 0.5, 0.7, 1.0)},
    "watering_can": {"dark_green": (0.08, 0.35, 0.15, 1.0), "light_green": (0.5, 0.85, 0.35, 1.0),
                     "yellow": (0.98, 0.85, 0.1, 1.0)},
}
GENERATORS: dict[str, Any] = {"spray_bottle": spray_bottle, "watering_can": watering_can}


@dataclass(frozen=True)
class SplitEntry:
    """One instance of a split: its name, split, colour and generator parameters."""

    category: str
    name: str
    split: str  # "train" | "test"
    color_rgba: tuple[float, float, float, float]
    params: Any  # SprayBottleParams | WateringCanParams


def normalised(category: str, params: Any) -> np.ndarray:
    """The continuous parameters of ``params`` mapped to [0, 1] by the category's ``RANGES``."""
    ranges = GENERATORS[category].RANGES
    d = params.as_dict()
    return np.array([(float(d[k]) - lo) / (hi - lo) for k, (lo, hi) in ranges.items()])


def _test_params(category: str, rng: np.random.Generator, i: int) -> Any:
    gen = GENERATORS[category]
    if category == "spray_bottle":
        return gen.sample_params(rng, guard=bool(i % 2))
    # the held-out cans carry rear handles, the handle the category's functional grasp is for
    return gen.sample_params(rng, rose=bool(i != 1), arch_handle=False)


def _train_colour(rng: np.random.Generator) -> tuple[float, float, float, float]:
    rgb = rng.uniform(0.15, 0.95, size=3)
    return (round(float(rgb[0]), 3), round(float(rgb[1]), 3), round(float(rgb[2]), 3), 1.0)


def build_splits(category: str) -> list[SplitEntry]:
    """Test then training entries of ``category``, deterministic (fixed seeds)."""
    gen = GENERATORS[category]
    entries: list[SplitEntry] = []
    rng_test = np.random.default_rng(TEST_SEED + (0 if category == "spray_bottle" else 1))
    for i, (name, colour) in enumerate(TEST_COLOURS[category].items()):
        entries.append(SplitEntry(category, name, "test", colour, _test_params(category, rng_test, i)))
    tests = np.array([normalised(category, e.params) for e in entries])
    rng = np.random.default_rng(TRAIN_SEED + (0 if category == "spray_bottle" else 1))
    n = 0
    while n < N_TRAIN[category]:
        params = gen.sample_params(rng)
        colour = _train_colour(rng)
        if np.min(np.linalg.norm(tests - normalised(category, params), axis=1)) < MIN_NORMALISED_DISTANCE:
            continue
        entries.append(SplitEntry(category, f"train_{n:02d}", "train", colour, params))
        n += 1
    return entries


def canonical_name(category: str, entries: list[SplitEntry]) -> str:
    """The typical training instance: the one nearest the mean of the training parameters.

    Watering cans consider rear-handle instances only (the functional grasp holds a rear handle).
    """
    train = [e for e in entries if e.split == "train"
             and not (category == "watering_can" and e.params.arch_handle)]
    x = np.array([normalised(category, e.params) for e in train])
    return train[int(np.argmin(np.linalg.norm(x - x.mean(axis=0), axis=1)))].name
