"""Body dimensions and segment inertial parameters from published tables.

>>> import vitruvian as vt
>>> body = vt.anthropometry.Anthropometry.from_percentile("female", 5)
>>> round(body.stature, 3)
1.525
"""

from vitruvian.anthropometry.body import SEXES, Anthropometry, percentile_value
from vitruvian.anthropometry.segments import SegmentInertia, segment_inertia

__all__ = ["SEXES", "Anthropometry", "SegmentInertia", "percentile_value", "segment_inertia"]
