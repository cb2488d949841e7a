"""The backend's state as named arrays, for checkpoints: PyBullet's own (its ``.bullet``
file), the pose, commands and counters the backend holds, its random generators and the
supervisor's; and the identity of the files it was built from."""

from __future__ import annotations

import hashlib
import json
import os
import tempfile

import numpy as np

from appraisal_flow.core.ports import Array, Event, Integer, PortType, Vector
from appraisal_flow.sim.bullet import p, quiet_c_output
from appraisal_flow.sim.motors import JOINTS
from appraisal_flow.sim.sensing import Readings

BYTES = object()  # a state entry of raw bytes (uint8, any length): PyBullet's, the rng's


def _digest(blob: np.ndarray) -> np.ndarray:
    return np.frombuffer(hashlib.sha256(blob.tobytes()).digest(), np.uint8).copy()


def _generator_bytes(rng: np.random.Generator) -> np.ndarray:
    return np.frombuffer(json.dumps(rng.bit_generator.state).encode(), np.uint8)


def _generator(values: dict[str, np.ndarray], key: str) -> np.random.Generator:
    """A generator put back from its state's JSON bytes, or a ValueError naming the key."""
    rng = np.random.default_rng()
    try:
        rng.bit_generator.state = json.loads(values[key].tobytes())
    except (ValueError, TypeError, KeyError, RecursionError) as exc:
        raise ValueError(f"environment state {key!r} is not a random generator's: {exc}") from None
    return rng


class EnvironmentState:
    """How ``PyBulletEnvironment`` saves and restores what changes while it runs."""

    def state(self) -> dict[str, np.ndarray]:
        """Everything that changes while running, as named arrays: PyBullet's whole state
        (``bullet``: its ``.bullet`` file as bytes, with their sha256), the pose, motor
        commands, motion and IR reading the backend holds, its counters, its random
        generator (``rng``: its state as JSON bytes) and the supervisor's. Not the records
        (take them first)."""
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "state.bullet")
            self.client.saveBullet(path)
            with open(path, "rb") as file:
                blob = np.frombuffer(file.read(), np.uint8).copy()
        return {
            "bullet": blob,
            "bullet_sha256": _digest(blob),
            "pose": np.array(self._pose),
            "motors": np.array([self.left, self.right]),
            "motion": np.array(self._motion),
            "ir": self.ir.copy(),
            "steps": np.array(self.steps),
            "clamped_commands": np.array(self.clamped_commands),
            "warned": np.array(self._warned),
            "rng": _generator_bytes(self.rng),
            "encoder_rng": _generator_bytes(self.encoder_rng),
            "counts": np.array(self._counts),
        } | {f"supervisor.{key}": value for key, value in self.supervisor.state().items()}

    def load_state(self, state: dict[str, np.ndarray]) -> Readings:
        """Continue from what ``state()`` gave, in an environment built from the same files
        and reset; the readings for the coming step. A state that does not fit (a missing
        or unknown key, a wrong shape or type, a corrupt or foreign PyBullet blob) is a
        ``ValueError`` naming what is wrong, and leaves the environment as it was."""
        expected = self._state_types()
        missing = [key for key in expected if key not in state]
        if missing:
            raise ValueError(f"environment state does not fit: missing {', '.join(missing)}")
        unknown = [key for key in state if key not in expected]
        if unknown:
            raise ValueError(f"environment state does not fit: unknown {', '.join(unknown)}")
        values = {key: np.asarray(value) for key, value in state.items()}
        for key, t in expected.items():
            value = values[key]
            if t is BYTES:
                fits = value.dtype == np.uint8 and value.ndim == 1 and value.size
                why = None if fits else f"{value.dtype}{list(value.shape)}, not bytes"
            else:
                why = t.check_array(value)
            if why:
                raise ValueError(f"environment state {key!r}: {why}")
        blob = values["bullet"]
        if not np.array_equal(_digest(blob), values["bullet_sha256"]):
            raise ValueError("environment state 'bullet' is corrupt: its sha256 does not match")
        supervisor = {
            key.removeprefix("supervisor."): value
            for key, value in values.items()
            if key.startswith("supervisor.")
        }
        rng, encoder_rng = _generator(values, "rng"), _generator(values, "encoder_rng")
        pose = tuple(float(v) for v in values["pose"])
        self._restore_bullet(blob, pose)
        self._pose = pose
        self.left, self.right = (int(v) for v in values["motors"])
        self._motion = tuple(float(v) for v in values["motion"])
        self.ir = values["ir"].astype(np.float64)
        self.steps = int(values["steps"])
        self.clamped_commands = int(values["clamped_commands"])
        self._warned = bool(values["warned"])
        self.rng, self.encoder_rng = rng, encoder_rng
        self._counts = tuple(float(v) for v in values["counts"])
        self.supervisor.load_state(supervisor)
        self._row_cache = None
        return self._readings

    def _state_types(self) -> dict[str, PortType | object]:
        """Each state key's type (``BYTES``: bytes of any length), checked by the port types
        as any value is: a command outside the motors' range, a zone this world lacks or a
        reading beyond the top are refused like a wrong shape or kind."""
        low, high = self._command_range
        types = {
            "bullet": BYTES,
            "bullet_sha256": Array(32, low=0, high=255, kind="int"),
            "pose": Vector(3),
            "motors": Vector(2, low, high, kind="int"),
            "motion": Vector(3),
            "ir": Vector(len(self.ir), 0, self._ir_max),
            "steps": Integer(0),
            "clamped_commands": Integer(0),
            "warned": Event(),
            "rng": BYTES,
            "encoder_rng": BYTES,
            "counts": Vector(2),
        }
        return types | {f"supervisor.{k}": t for k, t in self.supervisor.state_types().items()}

    def _restore_bullet(self, blob: np.ndarray, pose: tuple[float, float, float]) -> None:
        """Put PyBullet's state back from a ``.bullet`` blob, or leave it as it was and say
        why: PyBullet refuses it, or the robot it puts back is not at ``pose``."""
        undo = self.client.saveState()
        try:
            with tempfile.TemporaryDirectory() as folder:
                path = os.path.join(folder, "state.bullet")
                with open(path, "wb") as file:
                    file.write(blob.tobytes())
                with quiet_c_output():
                    self.client.restoreState(fileName=path)
                self._sent = None  # send the next velocities whatever PyBullet kept
            restored = tuple(s[0] for s in self._joint_states(self._body, JOINTS))
            if restored != pose:
                raise ValueError(
                    f"its robot stands at {restored}, the state's pose is {pose}: the blob "
                    "belongs to another state"
                )
        except (p.error, ValueError) as exc:
            self.client.restoreState(stateId=undo)
            reason = "PyBullet cannot restore it" if isinstance(exc, p.error) else str(exc)
            raise ValueError(
                f"environment state 'bullet' does not fit this world: {reason}"
            ) from None
        finally:
            self.client.removeState(undo)

    def identity(self) -> dict[str, str]:
        """Content hashes of the world and robot descriptions this environment was built
        from: a checkpoint made from other files does not fit."""
        return {
            "world": hashlib.sha256(self.world.model_dump_json().encode()).hexdigest()[:16],
            "robot": hashlib.sha256(self.spec.model_dump_json().encode()).hexdigest()[:16],
        }
