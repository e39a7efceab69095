"""Numerical solvers shared by the posture and motion problems.

:class:`CompiledSQP` runs a whole SQP (evaluation, QP, line search, convergence test) in
generated C, called once per solve; :class:`StartLibrary` keeps solved starts for cold solves
(nearest neighbour over a feature of the parameters, e.g. the reach target).
"""

from vitruvian.solvers.compiled_sqp import CompiledSQP, SQPOptions, SQPOutcome, available
from vitruvian.solvers.library import StartLibrary

__all__ = ["CompiledSQP", "SQPOptions", "SQPOutcome", "StartLibrary", "available"]
