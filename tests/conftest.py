"""Shared fixtures: a random-number generator and a cache of random URDF models.

Random models are written by :func:`random_urdf.random_urdf` into a session temporary
directory and loaded with :func:`locodyn.load_urdf`; each (base, shape, size, seed, gravity)
is built once per session.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np
import pytest

import locodyn as ld
from random_urdf import random_urdf


@dataclass(frozen=True)
class RandomCase:
    """A random tree: its URDF text and the locodyn model read from it."""

    base: str
    shape: str
    nbodies: int
    seed: int
    text: str
    model: ld.Model

    @property
    def id(self) -> str:
        return f"{self.base}-{self.shape}-{self.nbodies}-s{self.seed}"


@pytest.fixture
def rng(request) -> np.random.Generator:
    """A generator seeded from the test's node id: reproducible, and different for each test."""
    return np.random.default_rng(zlib.crc32(request.node.nodeid.encode()))


@pytest.fixture(scope="session")
def random_model(tmp_path_factory):
    """``random_model(base, shape, nbodies, seed, gravity=(0, 0, -9.81)) -> RandomCase``, cached.

    ``shape`` is ``"chain"`` or ``"branched"``; the URDF holds ``nbodies`` links (some merged by
    fixed joints, so the model may have fewer bodies); ``seed`` fixes the tree.
    """
    cache: dict = {}
    folder = tmp_path_factory.mktemp("random_urdf")

    def make(base: str, shape: str, nbodies: int, seed: int, gravity=(0.0, 0.0, -9.81)) -> RandomCase:
        key = (base, shape, nbodies, seed, tuple(float(g) for g in gravity))
        if key not in cache:
            gen = np.random.default_rng([seed, nbodies, shape == "branched"])
            # two links: no fixed joint, so that the model keeps one moving joint
            text = random_urdf(gen, nbodies, branched=(shape == "branched"), name=f"{shape}{nbodies}_{seed}",
                               fixed_fraction=0.0 if nbodies <= 2 else 0.15)
            path = folder / f"{shape}_{nbodies}_{seed}.urdf"
            path.write_text(text)
            model = ld.load_urdf(path, base=base, gravity=gravity)
            assert model.nv > model.nv_base, f"{path}: no moving joint"
            cache[key] = RandomCase(base, shape, nbodies, seed, text, model)
        return cache[key]

    return make
