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
from vitruvian.study.runner import Study, StudyRun, load_study, run_study, shares_table

__all__ = [
    "Family",
    "Manikin",
    "Study",
    "StudyRun",
    "boundary_manikins",
    "load_study",
    "percentile_manikins",
    "run_study",
    "sample_population",
    "shares_table",
]
