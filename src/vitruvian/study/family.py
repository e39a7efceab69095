r"""Manikin families: who a workplace study is run for.

A family lists :class:`Manikin` s, each of which becomes a :class:`~vitruvian.Model`:

* **sex × percentile** (:func:`percentile_manikins`): stature and body mass at one ANSUR II
  percentile, every other length scaled from stature (the models of
  :meth:`Model.from_anthropometry`, exactly);
* **measured people** (:func:`measured_manikin`): a model file written by
  ``vitruvian model --json -o FILE``, used as it is;
* a **sampled population** (:func:`sample_population`): stature, sitting height, arm length
  and body mass drawn from a multivariate normal with the ANSUR II means, standard deviations
  and correlations below;
* **boundary manikins** (:func:`boundary_manikins`) for multivariate accommodation: points on
  the hyper-ellipsoid that encloses a share p (90 %, 95 %) of the population in the four
  dimensions, along its principal axes and, optionally, their equal-weight combinations (the
  approach of Meindl, Hudson & Zehner 1993 and of Bittner 2000's A-CADRE family).

Data
----
:data:`ANSUR_STATISTICS` holds, per sex, the mean, the standard deviation (n − 1) and the
Pearson correlations of four dimensions, computed here (unweighted) from the public ANSUR II
working data files "ANSUR II MALE Public.csv" (4,082 men) and "ANSUR II FEMALE Public.csv"
(1,986 women) of the 2012 survey, Gordon C. C. et al. (2014), *2012 Anthropometric Survey of
U.S. Army Personnel: Methods and Summary Statistics*, NATICK/TR-15/007:

* stature — column ``stature`` [mm];
* sitting height — ``sittingheight`` [mm] (seat surface to vertex, sitting erect);
* arm length — ``acromionradialelength + radialestylionlength`` [mm], acromion to the wrist
  (radial styloid): the upper arm plus the forearm, without the hand;
* body mass — ``weightkg`` (in 0.1 kg in the file).

The means of stature and mass reproduce the project's percentile table
(:data:`~vitruvian.anthropometry.tables.ANSUR_PERCENTILES`; men 1756.2 mm, SD 68.6 mm), which
was computed from the same files. Gordon et al. (2014) also publish population-weighted
statistics; the numbers here are the unweighted sample's.

How the model honours the four dimensions
-----------------------------------------
The body model (:func:`vitruvian.model.human.build_human`) is parameterised by stature and body
mass, with segment lengths from de Leva (1996) as fractions of stature unless measured lengths
are given. A manikin's sitting height and arm length enter as measured lengths:

* **sitting height** S sets the legs: a person whose S differs by Δ = S − H·S̄/H̄ from a person
  of the same stature H with the population's mean proportion (S̄/H̄ of the sex) has legs
  (thigh + shank) shorter by Δ and a trunk (its three de Leva pieces) longer by Δ, each split
  in de Leva's proportions; head and neck keep their stature fractions. Standing height is
  unchanged, so the model's seated height (vertex above its ``seat_contact`` landmark)
  differs from the proportional model's by exactly Δ (tested).
* **arm length** A sets the arm: upper arm + forearm (joint centres) are longer by
  A − H·Ā/H̄, split in de Leva's upper-arm : forearm ratio. Hand length follows stature.
* **body mass** is the model's mass (segment masses by de Leva's fractions).

A manikin with the mean proportions (Δ = 0) is therefore the stature-scaled model. Body mass
is modelled as normal (ANSUR II mass is slightly right-skewed: the normal's 5th/95th
percentiles of men are 62.1/108.9 kg against the sample's 64.4/110.7 kg).

References
----------
* Gordon C. C. et al. (2014), NATICK/TR-15/007 (ANSUR II); public data files of the survey.
* de Leva P. (1996), *J. Biomech.* 29(9):1223–1230, Table 4.
* Meindl R. S., Hudson J. A., Zehner G. F. (1993), *A multivariate anthropometric method for
  crew station design*, Armstrong Laboratory; abridged as Zehner, Meindl & Hudson (1993),
  AL-TR-1992-0164 (principal components, the
  accommodation ellipse and its boundary cases).
* Bittner A. C. (2000), "A-CADRE: Advanced family of manikins for workstation design",
  *Proceedings of the IEA 2000 / HFES 2000 Congress* (boundary manikins on the
  hyper-ellipsoid, axis points and their combinations).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.stats import chi2

from vitruvian.anthropometry.body import SEXES, Anthropometry, percentile_value
from vitruvian.anthropometry.tables import DE_LEVA_LENGTH_FRACTION
from vitruvian.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from vitruvian.model import Model

#: The four dimensions of the population statistics, in this order (SI: m, m, m, kg).
DIMENSIONS: tuple[str, ...] = ("stature", "sitting_height", "arm_length", "body_mass")
_TRUNK = ("lower_trunk", "middle_trunk", "upper_trunk")
UNITS: dict[str, str] = {"stature": "m", "sitting_height": "m", "arm_length": "m",
                         "body_mass": "kg"}


@dataclass(frozen=True)
class PopulationStatistics:
    """Means, standard deviations and correlations of :data:`DIMENSIONS` for one sex.

    Attributes:
        sex: "male" or "female".
        n: Sample size.
        mean: Shape (4,), [m, m, m, kg].
        sd: Standard deviations (n − 1), shape (4,), same units.
        correlation: Pearson correlations, shape (4, 4).
        source: Where the numbers come from.
    """

    sex: str
    n: int
    mean: np.ndarray
    sd: np.ndarray
    correlation: np.ndarray
    source: str

    def __post_init__(self) -> None:
        for name in ("mean", "sd", "correlation"):
            value = np.array(getattr(self, name), dtype=float)
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def covariance(self) -> np.ndarray:
        """Covariance matrix, shape (4, 4), [m², m·kg, kg²]."""
        return self.correlation * np.outer(self.sd, self.sd)

    def mahalanobis(self, values: Any) -> np.ndarray:
        """Mahalanobis distance of points from the mean.

        Args:
            values: Shape (..., 4) in the order of :data:`DIMENSIONS` [m, m, m, kg].

        Returns:
            Shape (...), dimensionless.
        """
        z = (np.asarray(values, dtype=float) - self.mean) / self.sd
        return np.sqrt(np.einsum("...i,ij,...j->...", z, np.linalg.inv(self.correlation), z))


_SOURCE = ("ANSUR II (Gordon et al. 2014) public data, {n} {who}: unweighted mean, SD and "
           "Pearson correlations computed for this project")

#: ANSUR II statistics (see the module docstring for columns and source). Order of
#: :data:`DIMENSIONS`; means and SDs converted from mm and 0.1 kg to m and kg.
ANSUR_STATISTICS: dict[str, PopulationStatistics] = {
    "male": PopulationStatistics(
        sex="male", n=4082,
        mean=np.array([1.756215, 0.918290, 0.603127, 85.5240]),
        sd=np.array([0.068551, 0.035698, 0.030512, 14.2207]),
        correlation=np.array([[1.0000, 0.7791, 0.8168, 0.4689],
                              [0.7791, 1.0000, 0.4349, 0.4050],
                              [0.8168, 0.4349, 1.0000, 0.4162],
                              [0.4689, 0.4050, 0.4162, 1.0000]]),
        source=_SOURCE.format(n=4082, who="men")),
    "female": PopulationStatistics(
        sex="female", n=1986,
        mean=np.array([1.628473, 0.856626, 0.552529, 67.7582]),
        sd=np.array([0.064200, 0.033054, 0.029774, 10.9846]),
        correlation=np.array([[1.0000, 0.7643, 0.8090, 0.5335],
                              [0.7643, 1.0000, 0.3958, 0.4063],
                              [0.8090, 0.3958, 1.0000, 0.5133],
                              [0.5335, 0.4063, 0.5133, 1.0000]]),
        source=_SOURCE.format(n=1986, who="women")),
}


def _check_sex(sex: Any, where: str = "sex") -> str:
    if sex not in SEXES:
        raise InputError(f"{where}: {sex!r} is not a known sex; expected one of "
                         f"{', '.join(SEXES)}.")
    return str(sex)


def _positive(name: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value) or value <= 0:
        raise InputError(f"{name} must be a positive number ({unit}); got {value!r}.")
    return float(value)


@dataclass(frozen=True)
class Manikin:
    """One member of a family: a named body.

    Attributes:
        name: Unique within the family; used in file names (letters, digits, ``_-.``).
        sex: "male" or "female".
        stature: [m].
        body_mass: [kg].
        sitting_height: [m], or None for the stature-scaled proportion.
        arm_length: Acromion to wrist [m], or None for the stature-scaled proportion.
        percentile: The ANSUR II percentile of stature and mass, for a percentile manikin.
        model_file: A model file (measured person); the model is read from it.
        kind: "percentile", "measured", "sampled" or "boundary".
        source: How the numbers were obtained.
    """

    name: str
    sex: str
    stature: float
    body_mass: float
    sitting_height: float | None = None
    arm_length: float | None = None
    percentile: float | None = None
    model_file: str | None = None
    kind: str = "percentile"
    source: str = ""

    def __post_init__(self) -> None:
        if not self.name or not all(c.isalnum() or c in "_-." for c in self.name):
            raise InputError(f"manikin name {self.name!r} must be letters, digits, '_', '-' or "
                             f"'.' (it names result files).")
        _check_sex(self.sex, f"manikin {self.name!r}")
        _positive("stature", self.stature, "m")
        _positive("body_mass", self.body_mass, "kg")
        for name in ("sitting_height", "arm_length"):
            if getattr(self, name) is not None:
                _positive(name, getattr(self, name), "m")

    def values(self) -> np.ndarray:
        """The four dimensions (:data:`DIMENSIONS`), shape (4,); proportional ones filled in."""
        stats = ANSUR_STATISTICS[self.sex]
        ratio = stats.mean / stats.mean[0]
        sitting = self.sitting_height if self.sitting_height is not None else \
            self.stature * ratio[1]
        arm = self.arm_length if self.arm_length is not None else self.stature * ratio[2]
        return np.array([self.stature, sitting, arm, self.body_mass])

    def body(self) -> Anthropometry:
        """The :class:`Anthropometry` from which the model is built (module docstring).

        Raises:
            InputError: for a measured manikin (its body is in its model file).
        """
        if self.model_file is not None:
            raise InputError(f"manikin {self.name!r} is a measured person: its body is the "
                             f"model file {self.model_file!r}; use Manikin.model().")
        if self.percentile is not None and self.sitting_height is None and \
                self.arm_length is None:
            return Anthropometry.from_percentile(self.sex, self.percentile)
        lengths = proportion_lengths(self.sex, self.stature, sitting_height=self.sitting_height,
                                     arm_length=self.arm_length)
        return Anthropometry.from_measurements(sex=self.sex, stature=self.stature,
                                               body_mass=self.body_mass,
                                               segment_lengths=lengths or None)

    def model(self) -> Model:
        """The manikin's :class:`~vitruvian.Model`."""
        from vitruvian.model import Model

        if self.model_file is not None:
            from vitruvian.io.model_file import load_model

            return load_model(self.model_file)
        return Model.from_body(self.body())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields (SI units)."""
        return {"name": self.name, "sex": self.sex, "kind": self.kind,
                "stature": self.stature, "body_mass": self.body_mass,
                "sitting_height": self.sitting_height, "arm_length": self.arm_length,
                "percentile": self.percentile, "model_file": self.model_file,
                "source": self.source}


def proportion_lengths(sex: str, stature: float, *, sitting_height: float | None = None,
                       arm_length: float | None = None) -> dict[str, float]:
    """Measured segment lengths that give a stature-scaled model this sitting height and arm
    length (module docstring, "How the model honours ...").

    Args:
        sex: "male" or "female".
        stature: [m].
        sitting_height: [m]; None leaves the legs at de Leva's stature fractions.
        arm_length: Acromion to wrist [m]; None leaves the arm at de Leva's fractions.

    Returns:
        ``{segment: length [m]}``: ``thigh``, ``shank`` and the trunk pieces (sitting height),
        ``upper_arm`` and ``forearm`` (arm length).
    """
    stats = ANSUR_STATISTICS[_check_sex(sex)]
    fractions = DE_LEVA_LENGTH_FRACTION[sex]
    ratio = stats.mean / stats.mean[0]
    out: dict[str, float] = {}
    if sitting_height is not None:
        delta = sitting_height - stature * ratio[1]
        legs = (fractions["thigh"] + fractions["shank"]) * stature
        trunk = sum(fractions[k] for k in _TRUNK) * stature
        for name in ("thigh", "shank"):
            out[name] = fractions[name] * stature * (legs - delta) / legs
        for name in _TRUNK:
            out[name] = fractions[name] * stature * (trunk + delta) / trunk
    if arm_length is not None:
        delta = arm_length - stature * ratio[2]
        arm = (fractions["upper_arm"] + fractions["forearm"]) * stature
        for name in ("upper_arm", "forearm"):
            out[name] = fractions[name] * stature * (arm + delta) / arm
    return out


def model_dimensions(model: Model) -> dict[str, float]:
    """Stature, seated height, arm length and mass of a model, measured on the model.

    Seated height is the vertex (``head_top``) above the ``seat_contact`` landmark in the
    neutral standing posture; arm length is the upper arm plus the forearm (shoulder, elbow
    and wrist joint centres) of the model's anthropometry. Use these to compare models, not
    with ANSUR's surface landmarks.

    Returns:
        ``{"stature", "seated_height", "arm_length"}`` [m] and ``"body_mass"`` [kg].
    """
    from vitruvian.kinematics import Kinematics

    kin = Kinematics(model, model.neutral)
    seat = np.asarray(kin.position("seat_contact"))
    vertex = np.asarray(kin.position("head_top"))
    body = model.anthropometry
    lengths = body.segment_lengths()
    return {"stature": body.stature, "seated_height": float(vertex[2] - seat[2]),
            "arm_length": lengths["upper_arm"] + lengths["forearm"],
            "body_mass": model.total_mass}


# --------------------------------------------------------------------------- constructors
def percentile_manikins(sexes: Sequence[str] = ("female", "male"),
                        percentiles: Sequence[float] = (5, 50, 95)) -> list[Manikin]:
    """One manikin per sex and percentile (stature and mass at the ANSUR II percentile).

    >>> [m.name for m in percentile_manikins(["female"], [5, 95])]
    ['female_p05', 'female_p95']
    """
    out = []
    for sex in sexes:
        _check_sex(sex, "percentiles.sexes")
        for p in percentiles:
            if isinstance(p, bool) or not isinstance(p, (int, float)) or not 1 <= p <= 99:
                raise InputError(f"percentile {p!r} is outside 1–99; give stature percentiles "
                                 f"such as 5, 50, 95.")
            label = f"{int(p):02d}" if float(p).is_integer() else f"{p:g}".replace(".", "_")
            out.append(Manikin(
                name=f"{sex}_p{label}", sex=sex, kind="percentile", percentile=float(p),
                stature=percentile_value(sex, "stature", p),
                body_mass=percentile_value(sex, "body_mass", p),
                source=f"ANSUR II (2012) {p:g}th-percentile {sex}: stature and mass"))
    return out


def measured_manikin(path: str | Path, *, name: str | None = None) -> Manikin:
    """A measured person from a model file (``vitruvian model --json -o FILE``).

    Args:
        path: The model file.
        name: Manikin name; default the file's stem.
    """
    from vitruvian.io.model_file import load_model

    path = Path(path)
    if not path.is_file():
        raise InputError(f"model file {str(path)!r} does not exist; write one with "
                         f"`vitruvian model --json -o FILE`.")
    model = load_model(path)
    body = model.anthropometry
    return Manikin(name=name or path.stem, sex=body.sex, stature=body.stature,
                   body_mass=model.total_mass, kind="measured", model_file=str(path),
                   source=f"measured person, model file {path.name}")


def sample_population(n: int, *, sex: str = "both", female_share: float = 0.5,
                      seed: int = 0) -> list[Manikin]:
    """Draw ``n`` manikins from the ANSUR II multivariate normal of :data:`DIMENSIONS`.

    Args:
        n: Number of manikins (≥ 1).
        sex: "male", "female" or "both".
        female_share: With "both": the share of women (0–1); round(n × share) are women.
        seed: Seed of the random generator (``numpy.random.default_rng``): the same seed gives
            the same family.

    Returns:
        Manikins named ``female_s000``, ..., ``male_s000``, ... (women first).
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError(f"sample.n must be a whole number ≥ 1; got {n!r}.")
    if sex not in (*SEXES, "both"):
        raise InputError(f"sample.sex: {sex!r} is not known; expected male, female or both.")
    if not isinstance(female_share, (int, float)) or not 0.0 <= female_share <= 1.0:
        raise InputError(f"sample.female_share must lie in 0–1; got {female_share!r}.")
    counts = {"female": n if sex == "female" else 0, "male": n if sex == "male" else 0}
    if sex == "both":
        counts["female"] = int(round(n * female_share))
        counts["male"] = n - counts["female"]
    rng = np.random.default_rng(seed)
    out = []
    for s in ("female", "male"):
        if counts[s] == 0:
            continue
        stats = ANSUR_STATISTICS[s]
        draws = rng.multivariate_normal(stats.mean, stats.covariance, size=counts[s],
                                        method="cholesky")
        for k, (h, sh, arm, mass) in enumerate(draws):
            out.append(Manikin(name=f"{s}_s{k:03d}", sex=s, kind="sampled",
                               stature=float(h), sitting_height=float(sh),
                               arm_length=float(arm), body_mass=float(mass),
                               source=f"sampled from ANSUR II statistics, seed {seed}"))
    return out


def boundary_points(stats: PopulationStatistics, *, accommodation: float = 0.90,
                    combinations: bool = False, centre: bool = True
                    ) -> list[tuple[str, np.ndarray]]:
    r"""Points on the accommodation hyper-ellipsoid of ``stats``.

    Principal components of the standardised dimensions z = (x − μ)/σ: R = V Λ Vᵀ. The
    ellipsoid zᵀR⁻¹z = r² with r² = χ²₄⁻¹(p) encloses the share p of a multivariate normal
    population. Its points are z = V Λ^½ r u for unit vectors u: ±eᵢ (the 2·4 axis ends) and,
    with ``combinations``, the 2⁴ equal-weight sign patterns (±1, ±1, ±1, ±1)/2.

    Returns:
        ``[(label, values (4,))]``: ``"c"`` (centre), ``"pc1+"``..., ``"pc1+pc2-pc3+pc4-"``....
    """
    if not isinstance(accommodation, (int, float)) or not 0.0 < accommodation < 1.0:
        raise InputError(f"boundary.accommodation must lie strictly between 0 and 1 (e.g. 0.90 "
                         f"or 0.95); got {accommodation!r}.")
    k = len(DIMENSIONS)
    eigenvalues, vectors = np.linalg.eigh(stats.correlation)
    order = np.argsort(eigenvalues)[::-1]
    eigenvalues, vectors = eigenvalues[order], vectors[:, order]
    # a deterministic sign: each component's largest loading is positive
    vectors = vectors * np.sign(vectors[np.argmax(np.abs(vectors), axis=0), range(k)])
    radius = math.sqrt(float(chi2.ppf(accommodation, k)))
    directions: list[tuple[str, np.ndarray]] = []
    for i in range(k):
        for sign, text in ((1.0, "+"), (-1.0, "-")):
            u = np.zeros(k)
            u[i] = sign
            directions.append((f"pc{i + 1}{text}", u))
    if combinations:
        for pattern in range(2 ** k):
            signs = np.array([-1.0 if pattern >> (k - 1 - i) & 1 else 1.0 for i in range(k)])
            label = "".join(f"pc{i + 1}{'+' if s > 0 else '-'}" for i, s in enumerate(signs))
            directions.append((label, signs / math.sqrt(k)))
    points = [("c", stats.mean.copy())] if centre else []
    for label, u in directions:
        z = vectors @ (np.sqrt(eigenvalues) * radius * u)
        points.append((label, stats.mean + stats.sd * z))
    return points


def boundary_manikins(sexes: Sequence[str] = ("female", "male"), *,
                      accommodation: float = 0.90, combinations: bool = False,
                      centre: bool = True) -> list[Manikin]:
    """Boundary manikins of each sex on the accommodation hyper-ellipsoid (:func:`boundary_points`).

    Names: ``female_b90_c``, ``female_b90_pc1p``, ``female_b90_pc1m``, ... (accommodation in
    per cent; ``p``/``m`` for the + and − end of an axis).
    """
    out = []
    for sex in sexes:
        stats = ANSUR_STATISTICS[_check_sex(sex, "boundary.sexes")]
        tag = f"b{accommodation * 100:g}".replace(".", "_")
        for label, (h, sh, arm, mass) in boundary_points(
                stats, accommodation=accommodation, combinations=combinations, centre=centre):
            out.append(Manikin(
                name=f"{sex}_{tag}_{label.replace('+', 'p').replace('-', 'm')}",
                sex=sex, kind="boundary", stature=float(h), sitting_height=float(sh),
                arm_length=float(arm), body_mass=float(mass),
                source=f"boundary manikin {label} of the {accommodation:.0%} ANSUR II "
                       f"hyper-ellipsoid (stature, sitting height, arm length, mass)"))
    return out


@dataclass(frozen=True)
class Family:
    """An ordered family of uniquely named manikins.

    >>> family = Family(percentile_manikins(["male"], [50]))
    >>> len(family), family.names
    (1, ('male_p50',))
    """

    manikins: tuple[Manikin, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        manikins = tuple(self.manikins)
        object.__setattr__(self, "manikins", manikins)
        if not manikins:
            raise InputError("the family is empty: give at least one manikin (percentiles, "
                             "people, sample or boundary).")
        seen: set[str] = set()
        for m in manikins:
            if m.name in seen:
                raise InputError(f"manikin name {m.name!r} appears twice in the family; names "
                                 f"must be unique.")
            seen.add(m.name)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.manikins)

    def __len__(self) -> int:
        return len(self.manikins)

    def __iter__(self) -> Iterator[Manikin]:
        return iter(self.manikins)

    def __getitem__(self, index: int) -> Manikin:
        return self.manikins[index]
