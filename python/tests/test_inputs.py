"""What dh_dynamics.Robot takes and refuses: array-likes converted, wrong shapes, dtypes and
non-finite values raised as exceptions that say what and where, never a crash; batches of any
length, strided arrays, threads."""

import concurrent.futures
import inspect
import pathlib

import numpy as np
import pytest

import dh_dynamics as dh
from conftest import ROOT

PANDA = dh.Robot("franka_panda.yaml")
N = PANDA.dof
STUB = pathlib.Path(dh.__file__).with_name("__init__.pyi")


def states(count, seed=1):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-2.0, 2.0, (count, N)) for _ in range(3))


def test_array_likes_are_converted():
    q, qd, qdd = (row[0] for row in states(1))
    expected = PANDA.base_wrench(q, qd, qdd)
    assert np.array_equal(PANDA.base_wrench(list(q), tuple(qd), qdd), expected)
    assert np.array_equal(PANDA.joint_torques(np.zeros(N, np.int64), np.zeros(N, np.int32), np.zeros(N)),
                          PANDA.gravity_torques(np.zeros(N)))
    # float32 converted to float64 (its own rounding kept).
    assert np.array_equal(PANDA.gravity_wrench(q.astype(np.float32)),
                          PANDA.gravity_wrench(q.astype(np.float32).astype(np.float64)))
    # Big-endian float64 is the same numbers.
    assert np.array_equal(PANDA.base_wrench(q.astype(">f8"), qd, qdd), expected)


def test_strided_and_fortran_arrays_give_the_same_rows():
    q, qd, qdd = states(10)
    expected = PANDA.joint_torques(q, qd, qdd)
    wide = np.zeros((10, 2 * N))
    wide[:, ::2] = q
    assert np.array_equal(PANDA.joint_torques(wide[:, ::2], qd, qdd), expected)
    assert np.array_equal(PANDA.joint_torques(np.asfortranarray(q), qd, qdd), expected)
    assert np.array_equal(PANDA.joint_torques(q[::-1], qd[::-1], qdd[::-1]), expected[::-1])
    # The inputs are not written to.
    frozen = q.copy()
    frozen.flags.writeable = False
    assert np.array_equal(PANDA.joint_torques(frozen, qd, qdd), expected)


def test_empty_batches():
    empty = np.zeros((0, N))
    assert PANDA.base_wrench(empty, empty, empty).shape == (0, 6)
    assert PANDA.mass_matrix(empty).shape == (0, N, N)
    wrench, torques = PANDA.base_wrench_and_joint_torques(empty, empty, empty)
    assert wrench.shape == (0, 6) and torques.shape == (0, N)


def test_results_are_fresh_float64_arrays():
    q, qd, qdd = states(4)
    w = PANDA.base_wrench(q, qd, qdd)
    assert w.dtype == np.float64 and w.flags.c_contiguous and w.flags.writeable
    w[:] = 0  # Ours to change: the next call is unaffected.
    assert np.any(PANDA.base_wrench(q, qd, qdd) != 0)


@pytest.mark.parametrize("q, message", [
    (np.zeros(N - 1), f"q: expected shape ({N},) or (k, {N}) ({N} values, one per joint), got ({N - 1},)"),
    (np.zeros((3, N + 1)), f"q: expected shape ({N},) or (k, {N}) ({N} values, one per joint), got (3, {N + 1})"),
    (np.zeros((2, 3, N)), f"got (2, 3, {N})"),
    (np.float64(1.0), "got ()"),
])
def test_wrong_shapes_raise(q, message):
    with pytest.raises(ValueError) as error:
        PANDA.gravity_wrench(q)
    assert message in str(error.value)


def test_inputs_of_different_shapes_raise():
    q, qd, qdd = states(5)
    with pytest.raises(ValueError, match=r"q has shape \(5, 7\) but qd has shape \(4, 7\)"):
        PANDA.base_wrench(q, qd[:4], qdd)
    with pytest.raises(ValueError, match=r"q has shape \(5, 7\) but qdd has shape \(7,\)"):
        PANDA.base_wrench(q, qd, qdd[0])


@pytest.mark.parametrize("bad", [
    np.zeros(N, complex), np.array(["a"] * N), np.array([object()] * N), None, "0123456",
])
def test_wrong_dtypes_raise_type_errors(bad):
    with pytest.raises(TypeError, match="q: expected real numbers"):
        PANDA.gravity_torques(bad)


def test_ragged_lists_raise():
    with pytest.raises(ValueError, match="q: not an array of numbers"):
        PANDA.gravity_torques([[0.0] * N, [0.0]])


@pytest.mark.parametrize("value, shown", [(np.nan, "NaN"), (np.inf, "inf"), (-np.inf, "-inf")])
def test_non_finite_inputs_raise_with_their_index(value, shown):
    q, qd, qdd = states(6)
    qd[4, 2] = value
    with pytest.raises(ValueError, match=rf"qd\[4, 2\] is {shown}: the inputs must be finite"):
        PANDA.base_wrench(q, qd, qdd)
    tau = np.zeros(N)
    tau[3] = value
    with pytest.raises(ValueError, match=rf"tau\[3\] is {shown}"):
        PANDA.forward_dynamics(q[0], qd[0] * 0, tau)


def test_payloads_are_checked():
    with pytest.raises(ValueError, match="payload mass must be >= 0 kg, found -1"):
        PANDA.with_payload(-1.0, [0, 0, 0], [0] * 6)
    with pytest.raises(ValueError, match="payload inertia"):
        PANDA.with_payload(1.0, [0, 0, 0], [1.0, 1.0, 5.0, 0, 0, 0])  # breaks the triangle inequality
    with pytest.raises(ValueError, match="com: expected 3 values, got shape \\(2,\\)"):
        PANDA.with_payload(1.0, [0, 0], [0] * 6)
    with pytest.raises(ValueError, match="com"):
        PANDA.with_payload(1.0, [0, np.nan, 0], [0] * 6)
    carried = PANDA.with_payload(2.0, [0, 0, 0.1], [0.01, 0.01, 0.01, 0, 0, 0])
    assert carried.payload[0] == 2.0 and carried.payload[3] == pytest.approx(0.2)
    # The original is unchanged; a second payload replaces the first.
    assert PANDA.payload is None
    assert carried.with_payload(1.0, [0, 0, 0], [0] * 6).payload[0] == 1.0


def test_threads_share_a_robot():
    """The GIL is released while a batch runs; concurrent calls give each its own answer."""
    batches = [tuple(states(500, seed)) for seed in range(8)]
    expected = [PANDA.joint_torques(*b) for b in batches]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda b: PANDA.joint_torques(*b), batches))
    for ours, theirs in zip(results, expected):
        assert np.array_equal(ours, theirs)


def test_batches_split_over_threads_give_the_same_rows():
    q, qd, qdd = states(5000, seed=9)
    try:
        dh.set_threads(1)
        assert dh.threads() == 1
        alone = PANDA.base_wrench_and_joint_torques(q, qd, qdd)
        dh.set_threads(3)
        assert dh.threads() == 3
        split = PANDA.base_wrench_and_joint_torques(q, qd, qdd)
        for a, b in zip(alone, split):
            assert np.array_equal(a, b)
        # Each row is the row of its own state.
        assert np.array_equal(split[1][4321], PANDA.joint_torques(q[4321], qd[4321], qdd[4321]))
        with pytest.raises(ValueError, match="at least 1"):
            dh.set_threads(0)
    finally:
        dh.set_threads(None)
    assert dh.threads() >= 1


def test_every_function_of_the_api_table_is_a_method():
    """The rows of core/src/api.rs, read from the table's text, are Robot's methods, each with
    the table's inputs and documentation; the type stubs declare each one."""
    table = (ROOT / "core" / "src" / "api.rs").read_text()
    rows = [line.split("name:")[1].strip().rstrip(",") for line in table.splitlines()
            if line.strip().startswith("name:")]
    inputs = [line.split("inputs:")[1].strip().strip("[],").split(", ") for line in table.splitlines()
              if line.strip().startswith("inputs:")]
    assert len(rows) == len(inputs) >= 14
    stub = STUB.read_text()
    for name, arguments in zip(rows, inputs):
        method = getattr(dh.Robot, name)
        assert list(inspect.signature(method).parameters)[1:] == arguments, name
        assert method.__doc__ and "\n\nReturns " in method.__doc__, name
        assert f"def {name}(" in stub, f"{name} is not in {STUB.name}"


def test_the_stubs_give_the_keywords():
    """Each function's keywords as the module has them, read from its text signature."""
    stub = STUB.read_text()
    for function, names in ((dh.Robot.from_str, ("tip", "lock", "name")),
                            (dh.identify, ("source", "held_out", "sigma", "total_mass", "cutoff"))):
        parameters = inspect.signature(function).parameters
        for name in names:
            assert parameters[name].kind == inspect.Parameter.KEYWORD_ONLY, name
            assert f"{name}: " in stub, name


def test_the_stubs_declare_what_the_module_has():
    stub = STUB.read_text()
    for name in dh.__all__:
        assert (f"class {name}" in stub or f"def {name}(" in stub or f"{name}:" in stub), name
    public = [n for n in dir(dh.Robot) if not n.startswith("_")]
    for name in public:
        assert f"def {name}(" in stub, f"Robot.{name} is not in {STUB.name}"
    assert (STUB.parent / "py.typed").exists()
