"""The copy-paste example in docs/python.md runs and does what it says."""

import os
import re

import numpy as np

DOCS = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "python.md")


def test_docs_example_runs_and_fits_within_a_few_millimetres(tmp_path, capsys):
    text = open(DOCS).read()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "docs/python.md has no python example"
    code = blocks[0].replace("/tmp/pose.jsonl", str(tmp_path / "pose.jsonl"))
    scope = {}
    exec(compile(code, "docs/python.md", "exec"), scope)
    out = capsys.readouterr().out
    error_mm = float(re.search(r"mean joint error \(mm\): ([0-9.eE+-]+)", out).group(1))
    assert error_mm < 3.0
    assert scope["alpha"].shape == (len(scope["points"]), 16)
    np.testing.assert_allclose(scope["alpha"].sum(axis=1), 1.0, atol=1e-12)
    assert (tmp_path / "pose.jsonl").read_text().count("\n") == 1
