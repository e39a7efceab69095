"""Tasks (constraints) of a posture problem: reach, orientation, environment obstacles.

The tasks are defined in :mod:`vitruvian.tasks` (one protocol for posture and motion
problems); this module re-exports them under their historical names, the same objects.
"""

from __future__ import annotations

from vitruvian.geometry import perpendicular_basis
from vitruvian.tasks.kinematic import LookAt, Orientation, Reach
from vitruvian.tasks.obstacles import (
    BoxObstacle,
    CapsuleObstacle,
    MeshObstacle,
    Obstacle,
    ObstacleClearance,
    PlaneObstacle,
    SelfCollision,
    SphereObstacle,
    obstacle_from_dict,
    obstacle_to_dict,
)

__all__ = [
    "BoxObstacle",
    "CapsuleObstacle",
    "LookAt",
    "MeshObstacle",
    "Obstacle",
    "ObstacleClearance",
    "Orientation",
    "PlaneObstacle",
    "Reach",
    "SelfCollision",
    "SphereObstacle",
    "obstacle_from_dict",
    "obstacle_to_dict",
    "perpendicular_basis",
]
