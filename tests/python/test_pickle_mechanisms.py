"""Pickled states of the bound mechanism results (Loop, LocalMobility, LieClosure, ...): the
checks of __setstate__ (test_pickle covers the round trips of every class)."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
import screwjet as sj
from screwjet import _core


def fresh(name):
    cls = getattr(_core, name)
    return cls.__new__(cls)


MOBILITY = sj.local_mobility(sj.models.bennett(), np.zeros(4))
STATES = {
    "LocalMobility": lambda: MOBILITY.__getstate__(),
    "CompatibilityCondition": lambda: MOBILITY.conditions[0].__getstate__(),
    "LieClosure": lambda: sj.lie_closure(sj.models.four_bar().screws).__getstate__(),
    "MotionSpace": lambda: sj.motion_space(sj.models.panda(), np.zeros(7), 2).__getstate__(),
    "SingularityEscape": lambda: sj.singularity_escape(sj.models.ur5(), np.zeros(6)).__getstate__(),
}


def test_loop_state_is_checked_like_the_constructor():
    loop = sj.models.four_bar()
    state = loop.__getstate__()
    assert state[1] is loop.chain  # the chain object, pickled by its own state
    with pytest.raises(ValueError, match="Loop state: screws: contains NaN or inf"):
        fresh("Loop").__setstate__((1, state[1], np.full((6, 4), np.nan)))
    other = sj.models.bennett()
    with pytest.raises(ValueError, match="Loop state: chain: expected the chain of the loop's"):
        fresh("Loop").__setstate__((1, other.chain, loop.screws.copy()))
    with pytest.raises(ValueError, match=r"Loop state: chain: expected a screwjet Chain"):
        fresh("Loop").__setstate__((1, None, loop.screws.copy()))


def test_unpickled_loop_keeps_one_chain():
    loop = sj.models.bennett()
    back = pickle.loads(pickle.dumps(loop))
    assert back.chain is back.chain
    assert copy.copy(loop).chain is loop.chain  # a shallow copy shares the immutable chain
    assert copy.deepcopy(loop).chain is not loop.chain


def test_mechanism_state_messages_name_the_field():
    mobility = MOBILITY
    state = list(STATES["LocalMobility"]())
    state[6] = np.zeros((3, 1))  # a kernel of another number of joints than the branches
    match = r"LocalMobility state: branches\[0\]: expected a float64 array of shape \(3, n\)"
    with pytest.raises(ValueError, match=match):
        fresh("LocalMobility").__setstate__(tuple(state))
    state = list(STATES["LocalMobility"]())
    state[8] = (mobility.conditions[0], "x")
    with pytest.raises(ValueError, match=r"LocalMobility state: conditions\[1\]: expected"):
        fresh("LocalMobility").__setstate__(tuple(state))
    state = list(STATES["LieClosure"]())
    state[2] = "cone"
    with pytest.raises(ValueError, match="LieClosure state: kind: expected one of 'identity'"):
        fresh("LieClosure").__setstate__(tuple(state))
    state = list(STATES["SingularityEscape"]())
    state[5] = ("sideways",) * len(state[5])
    with pytest.raises(ValueError, match="SingularityEscape state: sides: expected one of"):
        fresh("SingularityEscape").__setstate__(tuple(state))
    state = list(STATES["CompatibilityCondition"]())
    state[4] = 1
    with pytest.raises(ValueError, match="CompatibilityCondition state: satisfied: expected a"):
        fresh("CompatibilityCondition").__setstate__(tuple(state))
    state = list(STATES["MotionSpace"]())
    state[1] = state[1].astype(np.float32)
    with pytest.raises(ValueError, match=r"MotionSpace state: basis: .*float32"):
        fresh("MotionSpace").__setstate__(tuple(state))


def test_loop_with_nearly_unit_axes_builds_and_pickles():
    # Chain.from_spatial rescales axes within 1e-6 of unit length; the loop's own check
    # compares with that chain (the Python Loop compared with the screws as given and refused)
    Y = sj.models.four_bar().screws * (1 + 1e-9)
    loop = sj.Loop.from_spatial(Y)
    back = pickle.loads(pickle.dumps(loop))
    assert back.screws.tobytes() == loop.screws.tobytes()
    assert sj.Loop(loop.chain, Y).n == 4


def test_loop_keeps_the_chain_it_was_given():
    loop = sj.models.bennett()
    again = sj.Loop(loop.chain, loop.screws)
    assert again.chain is loop.chain
    assert loop.chain is loop.chain  # built once, not per access


def test_result_arrays_are_views_not_copies():
    m = MOBILITY
    for name in ("kernel", "cokernel", "rulings"):
        first, second = getattr(m, name), getattr(m, name)
        assert not first.flags.writeable
        assert first.size == 0 or np.shares_memory(first, second), name
    closure = sj.lie_closure(sj.models.four_bar().screws)
    assert np.shares_memory(closure.basis, closure.basis)
    loop = sj.models.four_bar()
    assert np.shares_memory(loop.screws, loop.screws)
