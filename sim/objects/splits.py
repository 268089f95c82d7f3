"""The deterministic training, validation and held-out test sets of both categories (paper §V).

Training: 16 spray bottles and 8 watering cans (shape space, perception network, size prior).
Validation: six per category, for tuning, parameter searches and traced debugging (DESIGN.md §4).
Test: three per category named like the paper's (spray: white, blue, pink; can: dark_green,
light_green, yellow), for the paper benchmark only. Test parameters are drawn first; training
parameters are rejection-sampled so that every training instance is at least
``MIN_NORMALISED_DISTANCE`` from every test instance in the unit cube of the continuous
parameters (each range mapped to [0, 1]); validation parameters come last, from their own seed,
by the training sampler, rejection-sampled at ``MIN_NORMALISED_DISTANCE`` from every test *and*
every training instance. Validation cans all carry a rear handle (the training sampler with
``arch_handle=False``; the rose is drawn): the category's functional grasp holds a rear handle,
and so do the held-out cans. The validation draw comes last and from its own seed, so the training and
test draws, and so their files, do not depend on it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.objects import spray_bottle, watering_can

MIN_NORMALISED_DISTANCE = 0.9
TRAIN_SEED, TEST_SEED, VALIDATION_SEED = 2019, 623, 2525
N_TRAIN = {"spray_bottle": 16, "watering_can": 8}
N_VALIDATION = {"spray_bottle": 6, "watering_can": 6}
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
    split: str  # "train" | "validation" | "test"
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


def seed_of(split: str, category: str) -> int:
    """The seed of ``split``'s draw for ``category``: the split's base seed + 0 (spray) or + 1 (can)."""
    base = {"train": TRAIN_SEED, "validation": VALIDATION_SEED, "test": TEST_SEED}[split]
    return base + (0 if category == "spray_bottle" else 1)


def _rejection_sampled(category: str, split: str, prefix: str, n_wanted: int, far_from: np.ndarray,
                       **flags: bool) -> list[SplitEntry]:
    """``n_wanted`` entries by the training sampler (``flags`` fix its discrete choices), each at least
    ``MIN_NORMALISED_DISTANCE`` from every row of ``far_from`` (normalised parameters, (m, d))."""
    gen = GENERATORS[category]
    rng = np.random.default_rng(seed_of(split, category))
    entries: list[SplitEntry] = []
    while len(entries) < n_wanted:
        params = gen.sample_params(rng, **flags)
        colour = _train_colour(rng)
        if np.min(np.linalg.norm(far_from - normalised(category, params), axis=1)) < MIN_NORMALISED_DISTANCE:
            continue
        entries.append(SplitEntry(category, f"{prefix}_{len(entries):02d}", split, colour, params))
    return entries


def build_splits(category: str) -> list[SplitEntry]:
    """Test, training, then validation entries of ``category``, deterministic (fixed seeds)."""
    entries: list[SplitEntry] = []
    rng_test = np.random.default_rng(seed_of("test", category))
    for i, (name, colour) in enumerate(TEST_COLOURS[category].items()):
        entries.append(SplitEntry(category, name, "test", colour, _test_params(category, rng_test, i)))
    tests = np.array([normalised(category, e.params) for e in entries])
    entries += _rejection_sampled(category, "train", "train", N_TRAIN[category], tests)
    seen = np.array([normalised(category, e.params) for e in entries])
    flags = {"arch_handle": False} if category == "watering_can" else {}
    entries += _rejection_sampled(category, "validation", "val", N_VALIDATION[category], seen, **flags)
    return entries


def canonical_candidates(category: str, entries: list[SplitEntry]) -> list[SplitEntry]:
    """The training entries the canonical instance is chosen from: all of them, for watering cans those with
    a rear handle only (the functional grasp holds a rear handle)."""
    return [e for e in entries if e.split == "train" and not (category == "watering_can" and e.params.arch_handle)]


def canonical_name(category: str, entries: list[SplitEntry]) -> str:
    """The typical training instance: the one nearest the mean of the training parameters
    (``canonical_candidates``)."""
    train = canonical_candidates(category, entries)
    x = np.array([normalised(category, e.params) for e in train])
    return train[int(np.argmin(np.linalg.norm(x - x.mean(axis=0), axis=1)))].name
