"""The shipped car study (examples/studies/car_study.yaml: seat, wheel, sight lines, console
knob, dashboard button in the car interior mesh), in a smaller version for the test suite: the
5th-percentile woman and the 95th-percentile man through its three tasks. `make bench` runs
the whole 54-manikin family (benchmarks/bench_study.py)."""

from __future__ import annotations

import json
from dataclasses import replace

from vitruvian.data import example_path
from vitruvian.study import load_study, run_study
from vitruvian.study.family import Family


def test_the_car_study_runs_for_the_smallest_woman_and_the_largest_man(tmp_path):
    study = load_study(example_path("studies/car_study.yaml"))
    assert len(study.family) >= 50 and len(study.tasks) == 3      # what make bench runs
    picks = {m.name: m for m in study.family if m.name in ("female_p05", "male_p95")}
    assert sorted(picks) == ["female_p05", "male_p95"]
    small = replace(study, family=Family(tuple(picks[n] for n in sorted(picks))))
    run = run_study(small, tmp_path / "out", scheduler="sync", progress=False, pictures=1)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary == json.loads(json.dumps(run.summary))
    assert [t["manikins"] for t in summary["tasks"]] == [2, 2, 2]
    for task, row in zip(small.tasks, summary["tasks"], strict=True):
        # the shares are the verdicts of the result files on disk, one per manikin
        files = sorted((tmp_path / "out" / "results" / task.slug).glob("*.json"))
        assert len(files) == 2
        assert row["feasible"] == sum(json.loads(f.read_text())["feasible"] for f in files)
    by_task = {t["task"]: t for t in summary["tasks"]}
    # seated at the front of her track, the 5th-percentile woman's view of the road 15 m ahead
    # is hidden by the instrument hood; the 95th-percentile man sees it
    wheel = next(t for name, t in by_task.items() if "wheel" in name)
    assert "female_p05" in wheel["infeasible_manikins"]
    assert "male_p95" not in wheel["infeasible_manikins"]
    # both reach the console knob
    knob = next(t for name, t in by_task.items() if "knob" in name)
    assert knob["feasible"] == 2
    assert (tmp_path / "out" / "report.html").stat().st_size > 10_000
