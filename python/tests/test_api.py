"""The stubs describe the module, and long computations release the GIL."""

import ast
import os
import threading
import time

import numpy as np

import kcgmm
from kcgmm_testing import sample_pose

STUBS = os.path.join(os.path.dirname(__file__), "..", "kcgmm.pyi")


def test_stubs_name_every_public_attribute_of_the_module_and_nothing_else():
    tree = ast.parse(open(STUBS).read())
    stubbed = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stubbed.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            stubbed.add(node.target.id)
    stubbed = {n for n in stubbed if not n.startswith("_")}
    public = {n for n in dir(kcgmm) if not n.startswith("_")} | {"__version__"}
    assert stubbed | {"__version__"} == public
    for cls in ("Pose", "Model", "PointSet"):
        node = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls)
        members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        real = {n for n in dir(getattr(kcgmm, cls)) if not n.startswith("_")}
        assert real <= members, f"{cls}: {real - members} missing from the stubs"


def test_every_function_has_a_docstring():
    for name in dir(kcgmm):
        obj = getattr(kcgmm, name)
        if callable(obj) and not name.startswith("_") and not isinstance(obj, type):
            assert obj.__doc__ and len(obj.__doc__) > 40, name


def test_fit_releases_the_gil(hand):
    rng = np.random.default_rng(5)
    points, _ = sample_pose(hand, hand.rest_pose(), 400000, rng)
    points = kcgmm.PointSet(points)
    worker = threading.Thread(
        target=kcgmm.fit, args=(hand, points, hand.rest_pose()),
        kwargs={"max_iterations": 60, "tolerance": 0.0, "threads": 1})
    ticks, longest_gap = 0, 0.0
    start = last = time.perf_counter()
    worker.start()
    while worker.is_alive():
        time.sleep(0.001)
        now = time.perf_counter()
        ticks, longest_gap, last = ticks + 1, max(longest_gap, now - last), now
    worker.join()
    elapsed = time.perf_counter() - start
    assert elapsed > 0.05  # the fit took long enough to tell
    # Holding the GIL, the fit would stop this loop for (nearly) its whole duration.
    assert ticks >= 10 and longest_gap < 0.5 * elapsed, (ticks, longest_gap, elapsed)
