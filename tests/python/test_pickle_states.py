"""Malformed and corrupted pickled states: a ValueError naming the class and the field, never
a crash; a failed __setstate__ can be retried. The catalogue of objects is test_pickle's."""

from __future__ import annotations

import copyreg

import numpy as np
import pytest
import screwjet as sj
from screwjet import _core
from test_pickle import CATALOGUE, assert_same, spatial_chain

GARBAGE = [None, True, 2**70, -1, 0.5, "x", (), np.zeros(0), np.full((6, 3), np.nan), [[1]]]
BOUND = ["Chain", "Inertia", "DynamicModel", "ScrewDerivatives", "FkDerivatives"]
BOUND += ["Loop", "LocalMobility", "CompatibilityCondition", "LieClosure", "MotionSpace"]
BOUND += ["SingularityEscape", "Mechanism", "ClosureDerivatives", "MechanismSingularities"]
BOUND += ["MassMatrixDerivatives"]
BOUND += ["Tree"]


def fresh(name):
    cls = getattr(_core, name)
    return cls.__new__(cls)


@pytest.mark.parametrize("name", BOUND)
@pytest.mark.parametrize(
    "state", [None, 3, "state", (), (1,), (2, 0), [1, 2, 3], (True,)], ids=repr
)
def test_malformed_state_is_a_value_error(name, state):
    obj = fresh(name)
    with pytest.raises(ValueError, match=f"{name} state: "):
        obj.__setstate__(state)
    with pytest.raises(TypeError, match="not initialised"):
        obj.__getstate__()


@pytest.mark.parametrize("name", BOUND)
def test_corrupted_state_items_are_refused_or_rebuild(name):
    """Every item of a valid state replaced by garbage: ValueError naming it, or an object
    that works (a replacement can be valid: kinds None means 'inferred')."""
    good = CATALOGUE[name][0].__getstate__()
    for i in range(len(good)):
        for junk in GARBAGE:
            state = list(good)
            state[i] = junk
            obj = fresh(name)
            try:
                obj.__setstate__(tuple(state))
            except ValueError as error:
                message = str(error)
            else:
                obj.__getstate__()  # usable
                continue
            assert message.startswith(f"{name} state: "), message


def test_bad_state_messages_name_the_field():
    state = list(spatial_chain().__getstate__())
    state[2] = np.zeros((5, 3))
    with pytest.raises(ValueError, match=r"Chain state: screws: expected shape \(6, n\)"):
        fresh("Chain").__setstate__(tuple(state))
    state = list(sj.Inertia(1.0, [0, 0, 0], np.eye(3)).__getstate__())
    state[1] = -1.0
    with pytest.raises(ValueError, match=r"Inertia state: .*mass"):
        fresh("Inertia").__setstate__(tuple(state))
    state = list(CATALOGUE["ScrewDerivatives"][0].__getstate__())
    state[1] = np.zeros((6, 2))
    with pytest.raises(ValueError, match="ScrewDerivatives state: values: expected"):
        fresh("ScrewDerivatives").__setstate__(tuple(state))
    state[1] = CATALOGUE["ScrewDerivatives"][0].values.astype(np.float32)
    with pytest.raises(ValueError, match="float32"):
        fresh("ScrewDerivatives").__setstate__(tuple(state))


def test_failed_setstate_can_be_retried():
    obj = fresh("Chain")
    with pytest.raises(ValueError, match="Chain state: screws"):
        obj.__setstate__((1, "spatial", None, None, None, None, None))
    obj.__setstate__(spatial_chain().__getstate__())
    assert_same(spatial_chain(), obj)


@pytest.mark.parametrize("name", ["UrdfChain"])
def test_python_result_bad_state_is_a_value_error(name):
    obj = CATALOGUE[name][0]
    rebuild, (cls, fields) = copyreg.dispatch_table[type(obj)](obj)
    for bad in [None, [], {}, {**fields, "extra": 1}]:
        with pytest.raises(ValueError, match=f"{name} state: "):
            rebuild(cls, bad)
    with pytest.raises(ValueError, match="not a screwjet result class"):
        rebuild(dict, fields)
