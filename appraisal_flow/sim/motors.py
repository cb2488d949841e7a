"""The robot's motors and encoders: wheel commands in the robot file's range, one control
period driven through the physics substeps, and what the wheels' encoders count."""

from __future__ import annotations

import math
import warnings

import numpy as np

from appraisal_flow.sim.bullet import p

JOINTS = [0, 1, 2]  # the planar chain: x slide, y slide, z turn
VELOCITY = p.VELOCITY_CONTROL


ENCODER_STREAM = 0x656E63  # the encoders' noise: a stream of the reset's seed of its own


def encoder_generator(rng: np.random.Generator) -> np.random.Generator:
    """A generator for the encoders' noise, derived from the one the reset seeded (without
    spawning, which would change the seed sequence a later reset is given)."""
    seed = rng.bit_generator.seed_seq
    key = (*getattr(seed, "spawn_key", ()), ENCODER_STREAM)
    return np.random.default_rng(np.random.SeedSequence(seed.entropy, spawn_key=key))


class WheelMotors:
    """How ``PyBulletEnvironment`` drives its wheels for one control period."""

    def _constants(self) -> None:
        """The robot file's numbers that act() and set_motors() use every step, in SI units."""
        spec = self.spec
        self._speed_per_unit, self._wheel_base = spec.speed_per_unit, spec.wheel_base
        self._half_base = spec.wheel_base / 2
        self._substep = self.dt / self.substeps
        force = spec.physics.motor_force_n
        self._forces = [force, force, force * spec.radius]
        self._contact_tolerance = spec.physics.contact_tolerance_mm / 1000
        self._command_range = (spec.motors.command_min, spec.motors.command_max)
        self._half_base_mm = spec.wheels.base_mm / 2
        self._per_command = spec.motors.mm_per_s_per_unit * self.dt
        self._encoders = spec.encoders

    def set_motors(self, left: float, right: float) -> None:
        """Wheel commands, integers in the robot's range; others are rounded and clamped."""
        low, high = self._command_range
        if low <= left <= high and low <= right <= high:  # the usual case, and not NaN
            self.left, self.right = int(round(left)), int(round(right))
            return
        commands = []
        for value in (left, right):
            if not math.isfinite(value):
                raise ValueError(f"motor command {value} is not a finite number")
            if not low <= value <= high:
                self.clamped_commands += 1
                if not self._warned:
                    warnings.warn(f"motor command {value} clamped to {low}..{high}", stacklevel=2)
                    self._warned = True
                value = min(max(value, low), high)
            commands.append(int(round(value)))
        self.left, self.right = commands

    def act(self) -> None:
        """Drive one control period at the commanded wheel speeds, then let the supervisor look."""
        body, unit, h = self._body, self._speed_per_unit, self._substep
        v_left, v_right = self.left * unit, self.right * unit
        speed, turn = (v_left + v_right) / 2, (v_right - v_left) / self._wheel_base
        x0, y0, theta0 = self._pose
        for k in range(self.substeps):
            if turn or not k:  # going straight, every substep has the same velocity
                mid = theta0 + turn * h * (k + 0.5)  # heading at mid-substep: arcs, not chords
                velocity = [speed * math.cos(mid), speed * math.sin(mid), turn]
                if velocity != self._sent:  # the motors hold what they were sent last
                    self._motors(
                        body, JOINTS, VELOCITY, targetVelocities=velocity, forces=self._forces
                    )
                    self._sent = velocity
            self._step()
        (x, *_), (y, *_), (theta, *_) = self._joint_states(body, JOINTS)
        if not math.isfinite(x + y + theta):
            raise RuntimeError(f"physics diverged at step {self.steps}: pose {(x, y, theta)}")
        self._pose = (x, y, theta)
        dx, dy = x - x0, y - y0
        cos0, sin0 = math.cos(theta0), math.sin(theta0)
        forward, lateral, rotation = cos0 * dx + sin0 * dy, -sin0 * dx + cos0 * dy, theta - theta0
        self._motion = (forward * 1000, lateral * 1000, rotation)
        nearest, element = self._contact_tolerance, -1  # the touched solid, nearest first
        for point in self._contacts(bodyA=body):
            if point[8] < nearest:  # contactDistance, m
                nearest, element = point[8], self._element_of[point[2]]  # bodyUniqueIdB
        half_base = self._half_base
        commanded = max(abs(v_left), abs(v_right)) * self.dt
        moved = max(abs(forward - rotation * half_base), abs(forward + rotation * half_base))
        wrapped = math.atan2(math.sin(theta), math.cos(theta))
        self.supervisor.update((x, y, wrapped), math.hypot(dx, dy), element, commanded, moved)
        if self._encoders:
            self._count_wheels(forward * 1000, rotation)
        self.steps += 1

    def _count_wheels(self, forward_mm: float, rotation: float) -> None:
        """What each wheel's encoder counted over the step, mm: the wheel's rotation (here
        the travel of its contact point along the heading; the wheels do not slip, so a
        robot pushing against a plate stalls its wheels), disturbed by the robot file's
        relative noise and counted in whole ticks. Its own generator, so the IR's noise
        stays as it was whether or not a robot has encoders."""
        tick, sd = self._encoders.tick_mm, self._encoders.relative_sd
        turn = rotation * self._half_base_mm
        draw_left, draw_right = self.encoder_rng.standard_normal(2).tolist() if sd else (0, 0)
        self._counts = (
            round((forward_mm - turn) * (1 + sd * draw_left) / tick) * tick,
            round((forward_mm + turn) * (1 + sd * draw_right) / tick) * tick,
        )
