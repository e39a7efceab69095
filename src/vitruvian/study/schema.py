"""The study file (YAML or JSON), validated with pydantic.

```yaml
name: seated dashboard study
environment:                       # obstacles added to every task (posture-task obstacle forms)
  obstacles:
    - {type: box, center: [0.72, 0.0, 0.85], size: [0.12, 1.2, 0.20]}
manikins:                          # the family: any of these four, concatenated in this order
  percentiles: {sexes: [female, male], values: [5, 50, 95]}
  people: [people/alice.json]      # model files: vitruvian model --json -o FILE
  sample: {n: 40, sex: both, female_share: 0.5, seed: 1}
  boundary: {sexes: [female, male], accommodation: 0.90, combinations: false, centre: true}
tasks:
  - name: dashboard button
    posture: ../tasks/seated_dashboard_reach.yaml   # a posture task file (its human is replaced)
  - name: console button
    posture: ../tasks/seated_dashboard_reach.yaml
    targets: [{point: right_index_tip, position: [0.40, -0.25, 0.80]}]   # a reach: new target
  - name: trunk reach
    motion: ../motion/car_trunk_reach.yaml          # a motion task file
  - name: see the road
    posture: ../workplaces/car_driver.yaml
    see:                                            # sight lines from the eye point
      targets: {road_15m: [15.0, 0.37, -0.30], cluster: [0.675, 0.37, 0.75]}
      occluders: [{type: mesh, file: ../workplaces/car_wheel.glb, units: m}]   # + the task's meshes
      cone_deg: 1.0                                 # cone of rays around each line
      max_obscured: 0.0                             # share of the cone that may be blocked
assessments:
  measures: [discomfort, joint_displacement]        # comfort measures reported per manikin
  scores: [rula, reba]                              # ergonomic scores of the predicted posture
comfort: {discomfort_max: 0.05, rula_max: 4}        # what "comfortably" means
```

Paths are relative to the study file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from vitruvian.errors import InputError
from vitruvian.io.taskfile import ObstacleSpec, TargetSpec, Vector3, validate

#: Ergonomic scores a study can compute on a predicted posture.
SCORES: tuple[str, ...] = ("rula", "reba", "owas")
#: Comfort measures a study can report (functions of vitruvian.measures of (model, q)).
MEASURES: tuple[str, ...] = ("discomfort", "joint_displacement", "delta_potential_energy")
#: Most manikins and tasks in one study.
MAX_MANIKINS, MAX_TASKS = 10_000, 100

Percentile = Annotated[float, Field(ge=1, le=99)]
SexName = Literal["male", "female"]
MeasureName = Literal["discomfort", "joint_displacement", "delta_potential_energy"]
ScoreName = Literal["rula", "reba", "owas"]


def _both_sexes() -> list[SexName]:
    return ["female", "male"]


def _default_measures() -> list[MeasureName]:
    return ["discomfort"]


def _default_scores() -> list[ScoreName]:
    return ["rula"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class PercentilesSpec(_Strict):
    sexes: list[SexName] = Field(default_factory=_both_sexes, min_length=1)
    values: list[Percentile] = Field(default_factory=lambda: [5.0, 50.0, 95.0], min_length=1)


class SampleSpec(_Strict):
    n: int = Field(ge=1, le=MAX_MANIKINS)
    sex: Literal["male", "female", "both"] = "both"
    female_share: float = Field(default=0.5, ge=0, le=1)
    seed: int = Field(default=0, ge=0)


class BoundarySpec(_Strict):
    sexes: list[SexName] = Field(default_factory=_both_sexes, min_length=1)
    accommodation: float = Field(default=0.90, gt=0, lt=1)
    combinations: bool = False
    centre: bool = True


class ManikinsSpec(_Strict):
    percentiles: PercentilesSpec | None = None
    people: list[str] = []
    sample: SampleSpec | None = None
    boundary: BoundarySpec | None = None


class EnvironmentSpec(_Strict):
    obstacles: list[ObstacleSpec] = Field(default=[], max_length=1000)


class SeeSpec(_Strict):
    """Sight lines from the eye point of the predicted posture (posture tasks)."""

    targets: dict[str, Vector3] = Field(min_length=1, max_length=100)
    occluders: list[dict[str, Any]] = Field(default=[], max_length=100)
    cone_deg: float = Field(default=1.0, ge=0, le=10)
    max_obscured: float = Field(default=0.0, ge=0, le=1)


class TaskEntry(_Strict):
    name: str = Field(min_length=1, max_length=80)
    posture: str | None = None
    motion: str | None = None
    targets: list[TargetSpec] | None = None
    see: SeeSpec | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> TaskEntry:
        kinds = [k for k in ("posture", "motion") if getattr(self, k) is not None]
        if len(kinds) != 1:
            raise ValueError(f"give exactly one of posture or motion (a task file); got "
                             f"{kinds or 'neither'}")
        if self.see is not None and self.motion is not None:
            raise ValueError("see (sight lines) needs a posture task, not a motion")
        return self

    @property
    def kind(self) -> str:
        return "posture" if self.posture is not None else "motion"

    @property
    def file(self) -> str:
        value = self.posture if self.posture is not None else self.motion
        assert value is not None
        return value


class AssessmentsSpec(_Strict):
    measures: list[MeasureName] = Field(default_factory=_default_measures)
    scores: list[ScoreName] = Field(default_factory=_default_scores)


class ComfortSpec(_Strict):
    discomfort_max: float | None = Field(default=0.05, gt=0)
    rula_max: int | None = Field(default=4, ge=1, le=7)
    reba_max: int | None = Field(default=None, ge=1, le=15)


class SolverSpec(_Strict):
    max_iterations: int = Field(default=300, ge=1, le=10_000)
    solver: Literal["auto", "sqp", "ipopt"] = "auto"


class StudySpec(_Strict):
    name: str = "study"
    description: str = ""
    environment: EnvironmentSpec = EnvironmentSpec()
    manikins: ManikinsSpec
    tasks: list[TaskEntry] = Field(min_length=1, max_length=MAX_TASKS)
    assessments: AssessmentsSpec = AssessmentsSpec()
    comfort: ComfortSpec = ComfortSpec()
    solver: SolverSpec = SolverSpec()

    @model_validator(mode="after")
    def _consistent(self) -> StudySpec:
        names = [t.name for t in self.tasks]
        for name in names:
            if names.count(name) > 1:
                raise ValueError(f"task name {name!r} appears twice; task names must be unique")
        if self.comfort.rula_max is not None and "rula" not in self.assessments.scores:
            raise ValueError("comfort.rula_max needs 'rula' in assessments.scores")
        if self.comfort.reba_max is not None and "reba" not in self.assessments.scores:
            raise ValueError("comfort.reba_max needs 'reba' in assessments.scores")
        if self.comfort.discomfort_max is not None and \
                "discomfort" not in self.assessments.measures:
            raise ValueError("comfort.discomfort_max needs 'discomfort' in "
                             "assessments.measures")
        return self


def parse_study(data: Any, *, where: str = "study") -> StudySpec:
    """Validate a study object; one :class:`InputError` line naming the field, the value and
    what is allowed."""
    spec: StudySpec = validate(StudySpec, data, where)
    return spec


def read_study(path: str | Path) -> StudySpec:
    """Read and validate a study file (no task file is opened yet)."""
    from vitruvian.io.atomic import read_data_file

    path = Path(path)
    if not path.is_file():
        raise InputError(f"study file {str(path)!r} does not exist.")
    return parse_study(read_data_file(path, what="study file"),
                       where=f"study file {str(path)!r}")
