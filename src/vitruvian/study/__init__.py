"""Workplace studies: a family of manikins through a set of tasks, and who fits.

```python
import vitruvian.study as vs

study = vs.load_study("examples/studies/car_study.yaml")     # every input checked up front
run = vs.run_study(study, "out/car", scheduler="local", progress=True)
print(vs.shares_table(run.summary))
```

See :mod:`vitruvian.study.schema` for the study file and docs/study.md for the method.
"""

from vitruvian.study.family import (
    Family,
    Manikin,
    boundary_manikins,
    percentile_manikins,
    sample_population,
)
from vitruvian.study.runner import (
    Settings,
    Study,
    StudyRun,
    StudyTask,
    comfort_reasons,
    load_study,
    result_path,
    run_job,
    run_study,
    shares_table,
    summarise,
)
from vitruvian.study.schema import StudySpec, parse_study, read_study

__all__ = ["Family", "Manikin", "Settings", "Study", "StudyRun", "StudySpec", "StudyTask",
           "boundary_manikins", "comfort_reasons", "load_study", "parse_study",
           "percentile_manikins", "read_study", "result_path", "run_job", "run_study",
           "sample_population", "shares_table", "summarise"]
