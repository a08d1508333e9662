"""Lifecycle of the bound objects: made by __new__ alone, subclassed, initialised twice,
outliving what they came from. Each must raise a clear error, never crash or read garbage."""

from __future__ import annotations

import gc
import inspect

import numpy as np
import pytest
import screwjet as sj
from screwjet import _core

Y = np.array([[0, 0, 1, 0, 0, 0], [0, 1, 0, -0.3, 0, 0.1], [1, 0, 0, 0, 0.2, 0]], float).T
Q = np.array([0.3, -0.7, 1.1])

BOUND = sorted(
    n
    for n in dir(_core)
    if isinstance(getattr(_core, n), type)
    and n != "Frame"  # an enum.Enum
    and not issubclass(getattr(_core, n), BaseException)  # ArgumentTypeError: a plain exception
)


def chain():
    return sj.Chain.from_spatial(Y, np.eye(4))


def inertia():
    return sj.Inertia(1.0, [0.0, 0.0, 0.1], np.diag([0.02, 0.03, 0.04]))


def model():
    return sj.DynamicModel(chain(), [inertia()] * 3)


def bare(name):
    cls = getattr(_core, name)
    return cls.__new__(cls)


def test_every_bound_class_is_covered():
    assert BOUND == [
        "Chain",
        "ClosureDerivatives",
        "CompatibilityCondition",
        "DynamicModel",
        "FkDerivatives",
        "Inertia",
        "LieClosure",
        "LocalMobility",
        "Loop",
        "MassMatrixDerivatives",
        "Mechanism",
        "MechanismSingularities",
        "MotionSpace",
        "ScrewDerivatives",
        "SingularityEscape",
        "Tree",
    ]


DUNDERS = ("__repr__", "__len__", "__getstate__", "__reduce__")


def members(cls):
    """Public properties and instance methods, and the dunders the class defines."""
    out = []
    for name in dir(cls):
        if name.startswith("_") and not (name in DUNDERS and name in vars(cls)):
            continue
        if not isinstance(inspect.getattr_static(cls, name), (staticmethod, classmethod)):
            out.append(name)
    return out


# Members with a required argument get a valid one (the refusal comes from self).
REQUIRED_ARGUMENTS = {
    ("Tree", "chain"): (0,),
    ("Tree", "support"): (0,),
    ("Mechanism", "close"): (np.zeros(7),),
    ("Mechanism", "closure_residual"): (np.zeros(7),),
    ("Mechanism", "constraint_jacobian"): (np.zeros(7),),
    ("Mechanism", "path_to"): (1,),
}


def use(obj, member):
    value = getattr(obj, member)
    if callable(value):
        value(*REQUIRED_ARGUMENTS.get((type(obj).__name__, member), ()))


@pytest.mark.parametrize("name", BOUND)
def test_new_without_init_raises_everywhere(name):
    obj = bare(name)
    names = members(type(obj))
    assert names
    for member in names:
        with pytest.raises(TypeError, match=f"{name} was not initialised"):
            use(obj, member)


def test_functions_taking_an_uninitialised_object_raise():
    c, m = bare("Chain"), bare("DynamicModel")
    for call in (
        lambda: sj.fk(c, Q),
        lambda: sj.jacobian(c, Q),
        lambda: sj.screw_derivatives(c, Q, 2),
        lambda: sj.fk_derivatives(c, Q, 1),
        lambda: sj.body_poses(c, Q),
        lambda: sj.DynamicModel(c, [inertia()] * 3),
    ):
        with pytest.raises(TypeError, match="Chain was not initialised"):
            call()
    for call in (lambda: sj.mass_matrix(m, Q), lambda: sj.inverse_dynamics(m, Q, Q, Q)):
        with pytest.raises(TypeError, match="DynamicModel was not initialised"):
            call()
    with pytest.raises(TypeError, match="Inertia was not initialised"):
        sj.DynamicModel(chain(), [inertia(), bare("Inertia"), inertia()])
    with pytest.raises(TypeError, match="Loop was not initialised"):
        sj.local_mobility(bare("Loop"), np.zeros(4))
    with pytest.raises(TypeError, match="Chain was not initialised"):
        sj.Loop(bare("Chain"), Y)


def test_every_function_survives_uninitialised_arguments():
    """Every public function, with each uninitialised object first: an error, never a crash."""
    functions = [getattr(_core, n) for n in dir(_core) if not n.startswith("_")]
    functions = [f for f in functions if callable(f) and not isinstance(f, type)]
    for f in functions:
        for name in BOUND:
            for args in ((), (Q,), (Q, 1), (Q, Q, Q)):
                try:
                    f(bare(name), *args)
                except ValueError:  # incl. ArgumentTypeError: a wrong argument, named
                    pass
                except TypeError as error:
                    message = str(error)
                    assert "not initialised" in message or "incompatible" in message, message


def test_python_subclass_without_base_init_is_refused():
    class Sub(sj.Chain):
        def __init__(self):
            pass

    with pytest.raises(TypeError, match=r"__init__\(\) must be called"):
        Sub()
    with pytest.raises(TypeError, match="Chain was not initialised"):
        _ = Sub.__new__(Sub).dof


def test_python_subclass_with_base_init_works():
    class Heavy(sj.Inertia):
        def __init__(self, mass):
            super().__init__(mass, [0, 0, 0], np.eye(3))

    h = Heavy(3.0)
    assert h.mass == 3.0
    assert np.array_equal(sj.mass_matrix(sj.DynamicModel(chain(), [h] * 3), Q).shape, (3, 3))


@pytest.mark.parametrize(
    ("obj", "args"),
    [
        (inertia, (2.0, [0, 0, 0], np.eye(3))),
        (model, (chain(), [inertia()] * 3)),
        (sj.models.four_bar, (sj.models.bennett().chain, sj.models.bennett().screws)),
        (
            lambda: sj.mechanism_models.watt_six_bar().mechanism,
            ([(0, 1), (1, 0)], np.tile([[0.0], [0], [1], [0], [0], [0]], 2)),
        ),
    ],
    ids=["Inertia", "DynamicModel", "Loop", "Mechanism"],
)
def test_init_twice_is_refused(obj, args):
    o = obj()
    before = o.__getstate__()
    with pytest.raises(TypeError, match="already initialised"):
        o.__init__(*args)
    after = o.__getstate__()
    assert repr(before) == repr(after)


@pytest.mark.parametrize("name", BOUND)
def test_setstate_twice_is_refused(name):
    make = {
        "Chain": chain,
        "Inertia": inertia,
        "DynamicModel": model,
        "ScrewDerivatives": lambda: sj.screw_derivatives(chain(), Q, 2),
        "FkDerivatives": lambda: sj.fk_derivatives(chain(), Q, 2),
        "Loop": sj.models.bennett,
        "LocalMobility": lambda: sj.local_mobility(sj.models.bennett(), np.zeros(4)),
        "CompatibilityCondition": lambda: sj.local_mobility(
            sj.models.bennett(), np.zeros(4)
        ).conditions[0],
        "LieClosure": lambda: sj.lie_closure(Y),
        "MotionSpace": lambda: sj.motion_space(chain(), Q, 2),
        "SingularityEscape": lambda: sj.singularity_escape(chain(), Q),
        "MassMatrixDerivatives": lambda: sj.mass_matrix_derivatives(model(), Q, 2, compact=True),
        "Mechanism": lambda: sj.mechanism_models.watt_six_bar().mechanism,
        "ClosureDerivatives": lambda: sj.closure_derivatives(
            sj.mechanism_models.watt_six_bar().mechanism, np.zeros(7), [1], [[1.0]]
        ),
        "MechanismSingularities": lambda: sj.classify_singularities(
            sj.mechanism_models.watt_six_bar().mechanism, np.zeros(7), [1], 5
        ),
        "Tree": lambda: sj.Tree.from_spatial([-1, 0, 0], Y),
    }[name]
    o = make()
    other = bare(name)
    other.__setstate__(o.__getstate__())
    with pytest.raises(TypeError, match="already initialised"):
        other.__setstate__(o.__getstate__())
    assert repr(other.__getstate__()) == repr(o.__getstate__())


def test_init_with_a_foreign_self_is_a_type_error():
    with pytest.raises(TypeError):
        sj.Inertia.__init__(5, 1.0, [0, 0, 0], np.eye(3))
    with pytest.raises(TypeError):
        sj.Chain.__setstate__(inertia(), chain().__getstate__())


def test_results_outlive_their_chain_and_model():
    c = chain()
    d = sj.screw_derivatives(c, Q, 2, "body")
    f = sj.fk_derivatives(c, Q, 2)
    expected_d, expected_f = d.dense(), f.dense()
    m = sj.DynamicModel(c, [inertia()] * 3)
    expected_m = sj.mass_matrix(m, Q)
    del c
    gc.collect()
    assert d.dense().tobytes() == expected_d.tobytes()
    assert f.dense().tobytes() == expected_f.tobytes()
    assert sj.mass_matrix(m, Q).tobytes() == expected_m.tobytes()
    own = m.chain
    del m
    gc.collect()
    assert sj.fk(own, Q).shape == (4, 4)


def test_mechanism_results_outlive_their_loop_and_chain():
    loop = sj.models.bennett()
    m = sj.local_mobility(loop, np.zeros(4))
    screws, kernel = loop.screws, m.kernel  # views of the C++ results, kept alive by them
    expected_screws, expected_kernel = screws.copy(), kernel.copy()
    del loop, m
    gc.collect()
    assert screws.tobytes() == expected_screws.tobytes()
    assert kernel.tobytes() == expected_kernel.tobytes()


def test_mechanism_arrays_cannot_be_made_writeable():
    m = sj.local_mobility(sj.models.bennett(), np.zeros(4))
    for a in (m.kernel, m.cokernel, m.rulings, *m.branches, sj.models.bennett().screws):
        assert not a.flags.writeable
        with pytest.raises(ValueError, match="WRITEABLE"):
            a.flags.writeable = True
