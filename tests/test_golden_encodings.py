"""The encodings' answers on a fixed set of problems stay as recorded
(``benchmarks/golden_encodings.py``, its ``--quick`` subset; the whole set is
``python benchmarks/golden_encodings.py --check benchmarks/results/golden-encodings.json``)."""

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _script():
    spec = importlib.util.spec_from_file_location("golden_encodings",
                                                  ROOT / "benchmarks" / "golden_encodings.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_quick_answers_are_the_recorded_ones():
    golden = json.loads((ROOT / "benchmarks" / "results" / "golden-encodings.json").read_text())
    now = json.loads(json.dumps(_script().run(quick=True)))
    assert len(now) >= 40
    assert {k: v for k, v in now.items() if golden.get(k) != v} == {}
