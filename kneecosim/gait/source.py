"""The gait reference as a scenario component (kind `gait_reference`): a recorded mean cycle replayed
periodically (GaitReference) as a source block whose ports the master samples as functions of time."""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field, model_validator

from kneecosim.component import Port, TimeSource
from kneecosim.extension import SourceConfig, SourceContext, Strict
from kneecosim.gait.errors import GaitDataError
from kneecosim.gait.reference import GaitReference
from kneecosim.gait.strides import lookup_trial, trial_paths
from kneecosim.gait.wbds import load_wbds_trial

#: The component kind a scenario writes.
KIND = "gait_reference"


class TrialSpec(Strict):
    """A walking trial: a shipped one by subject and trial, or any WBDS file pair by path."""

    subject: str | None = None
    trial: str | None = None
    ang: str | None = None
    knt: str | None = None
    mass_kg: Annotated[float, Field(gt=0, le=300)] | None = None
    height_m: Annotated[float, Field(gt=0.5, le=2.5)] | None = None
    stride_s: Annotated[float, Field(gt=0.3, le=5.0)] | None = None
    speed_m_s: Annotated[float, Field(gt=0, le=10.0)] | None = None
    side: Literal["R", "L"] = "R"

    @model_validator(mode="after")
    def _one_way(self) -> TrialSpec:
        shipped = self.subject is not None or self.trial is not None
        files = self.ang is not None or self.knt is not None
        if shipped == files:
            raise ValueError("give either subject + trial (shipped data) or ang + knt (file paths)")
        if shipped and (self.subject is None or self.trial is None):
            raise ValueError("a shipped trial needs both subject and trial")
        if files and (self.ang is None or self.knt is None or self.mass_kg is None or self.stride_s is None):
            raise ValueError("a trial from files needs ang, knt, mass_kg and stride_s")
        return self


class GaitReferenceConfig(SourceConfig):
    """Signal source replaying a recorded mean gait cycle as a periodic reference."""

    kind: Literal["gait_reference"]
    trial: TrialSpec
    start_phase: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.0


GAIT_PORTS: tuple[Port, ...] = (
    Port("thigh.phi", "rad", "Thigh angle from vertical, + forward"),
    Port("thigh.w", "rad/s", "Thigh angular velocity"),
    Port("thigh.a", "rad/s2", "Thigh angular acceleration"),
    Port("thigh.j", "rad/s3", "Thigh angular jerk"),
    Port("knee.phi", "rad", "Recorded knee angle, + flexion"),
    Port("knee.w", "rad/s", "Recorded knee angular velocity"),
    Port("knee.a", "rad/s2", "Recorded knee angular acceleration"),
    Port("knee.j", "rad/s3", "Recorded knee angular jerk"),
    Port("knee.tau", "N.m", "Recorded inverse-dynamics knee moment, + flexion"),
    Port("hip.phi", "rad", "Recorded hip angle (thigh relative to pelvis), + flexion"),
    Port("phase", "1", "Gait phase, 0 = heel strike, 1 = next heel strike"),
    Port("stride", "1", "Stride index since the start of the run"),
    Port("stance", "1", "1 in stance (before toe-off), 0 in swing"),
)
#: GaitReference.sample keys of the ports whose key is not the port name with "_" for "." (thigh.phi: thigh_phi)
_KEYS = {"stride": "stride_index"}


class GaitSource(TimeSource):
    """Recorded mean cycle repeated periodically (kneecosim.gait.GaitReference) as a source block."""

    outputs = GAIT_PORTS

    def __init__(
        self, name: str, reference: GaitReference, height_m: float | None = None, speed_m_s: float | None = None
    ) -> None:
        self.name = name
        self.reference = reference
        self.mass_kg = reference.trial.mass_kg
        self.height_m = height_m
        self.speed_m_s = speed_m_s  # treadmill speed, when the trial's table gives it
        self.stride_s = reference.stride_s

    def sample(self, t: np.ndarray) -> np.ndarray:
        values = self.reference.sample(t)
        keys = (_KEYS.get(p.name, p.name.replace(".", "_")) for p in GAIT_PORTS)
        return np.vstack([np.asarray(values[key], dtype=np.float64) for key in keys])

    def values(self) -> dict[str, float | None]:
        """The subject's mass and height, for {from: <gait>.mass_kg} (e.g. a leg model's segment masses)."""
        return {"mass_kg": self.mass_kg, "height_m": self.height_m}

    def summary(self) -> dict[str, object]:
        trial = self.reference.trial
        return {
            "trial": trial.name,
            "side": trial.side,
            "mass_kg": self.mass_kg,
            "stride_s": self.stride_s,
            "speed_m_s": self.speed_m_s,
            "toe_off_fraction": self.reference.toe_off_fraction,
            "closure_mismatch": self.reference.closure_mismatch,
            "nan_force_rows_as_no_contact": dict(trial.nan_force_rows),
        }


def build_gait_source(name: str, cfg: GaitReferenceConfig, context: SourceContext) -> GaitSource:
    """Load the trial a gait_reference names (shipped, or a WBDS file pair relative to the scenario's folder);
    a problem with its files is a one-line error at the trial field."""
    spec = cfg.trial
    try:
        if spec.subject is not None and spec.trial is not None:
            info = lookup_trial(spec.subject, spec.trial)
            ang, knt = trial_paths(spec.subject, spec.trial)
            mass = spec.mass_kg if spec.mass_kg is not None else info.mass_kg
            stride = spec.stride_s if spec.stride_s is not None else info.stride_s
            height = spec.height_m if spec.height_m is not None else info.height_m
            speed = spec.speed_m_s if spec.speed_m_s is not None else info.speed_m_s
            label = f"{spec.subject}{spec.trial}"
        else:
            assert spec.ang is not None and spec.knt is not None and spec.mass_kg is not None
            assert spec.stride_s is not None
            ang, knt = context.path(spec.ang), context.path(spec.knt)
            for key, p in (("ang", ang), ("knt", knt)):
                if not p.is_file():
                    raise context.fail(("trial", key), f"file '{p}' does not exist")
            mass, stride, height, speed = spec.mass_kg, spec.stride_s, spec.height_m, spec.speed_m_s
            label = ang.name.removesuffix("ang.txt")
        trial = load_wbds_trial(ang, knt, mass_kg=mass, stride_s=stride, side=spec.side, name=label)
    except GaitDataError as exc:
        raise context.fail(("trial",), str(exc)) from None
    return GaitSource(name, GaitReference(trial, start_phase=cfg.start_phase), height_m=height, speed_m_s=speed)


def stride_seconds(sources: dict[str, TimeSource]) -> float | None:
    """The unit `strides`: one stride of the scenario's first gait reference."""
    return next((s.stride_s for s in sources.values() if isinstance(s, GaitSource)), None)
