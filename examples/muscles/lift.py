"""Muscle activations for an example lift: a 5 kg box raised from hip to chest height.

Quasi-static torques (gravity and the load through Jacobians) at each of 30 frames, then seed
Eq. 25 over the 38 action lines of the right arm, warm-started frame to frame. Writes a plot of
the activations and a picture of the muscle lines coloured by activation.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import vitruvian as vt
from vitruvian.muscles import MuscleGeometry, muscle_activations, static_torques, upper_extremity
from vitruvian.muscles.plot import plot_activations, plot_muscle_lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/muscles"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    model = vt.Model.from_anthropometry()
    msk = upper_extremity(model)
    dofs = model.group("right_arm")
    geometry = MuscleGeometry(msk, coordinates=dofs)
    s = np.linspace(0.0, 1.0, 30)
    frames = [model.state_from_joints({"right_shoulder_flexion": 0.2 + 0.6 * x,
                                       "right_elbow_flexion": 1.2 + 0.6 * x,
                                       "right_forearm_pronation": 0.2}).q for x in s]
    q = np.array(frames)
    tau = static_torques(model, q, load_mass=5.0)
    result = muscle_activations(msk, q, tau, dofs=dofs, geometry=geometry, reserves=None,
                                allow_failure=True)
    print(result.message)
    print(result.report())
    plot_activations(result, args.out / "lift_activations.png", times=s)
    plot_muscle_lines(geometry, q[-1], result.activations[-1], args.out / "lift_lines.png")
    top = np.argsort(result.activations[-1])[::-1][:6]
    print("top activations at the last frame:",
          ", ".join(f"{result.muscles[k]} {result.activations[-1, k]:.2f}" for k in top))


if __name__ == "__main__":
    main()
