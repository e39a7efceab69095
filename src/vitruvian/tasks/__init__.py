"""Tasks: what a posture or a motion must do, as CasADi terms (one protocol for every problem).

A task (:class:`Task`) declares its NLP parameters (:class:`Parameter`) and turns a posture
(:class:`Context`) into terms (:class:`Term`: equality, inequality or cost). Problems contain no
code for a particular task kind, so a task written in a few lines works in them; see
:mod:`vitruvian.tasks.base` for the contract and docs/extending.md for an example.

>>> import vitruvian as vt
>>> vt.tasks.Reach is vt.posture.Reach
True
"""

from vitruvian.tasks.base import Context, Kind, Parameter, Task, Term
from vitruvian.tasks.kinematic import LookAt, Orientation, Reach
from vitruvian.tasks.markers import Marker, MarkerTracking
from vitruvian.tasks.obstacles import (
    BoxObstacle,
    CapsuleObstacle,
    MeshObstacle,
    ObstacleClearance,
    PlaneObstacle,
    SelfCollision,
    SphereObstacle,
)

__all__ = [
    "BoxObstacle",
    "CapsuleObstacle",
    "Context",
    "Kind",
    "LookAt",
    "Marker",
    "MarkerTracking",
    "MeshObstacle",
    "ObstacleClearance",
    "Orientation",
    "Parameter",
    "PlaneObstacle",
    "Reach",
    "SelfCollision",
    "SphereObstacle",
    "Task",
    "Term",
]
