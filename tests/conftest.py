"""Shared fixtures: the paper's manipulator and seeded random manipulators and motions."""

from __future__ import annotations

import numpy as np
import pytest

import upu3


@pytest.fixture
def paper_manipulator() -> upu3.Manipulator:
    return upu3.Manipulator.paper()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)
