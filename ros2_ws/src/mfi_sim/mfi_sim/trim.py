"""Hover trim: where the centre of mass sits fore-aft relative to the wing hinges.

The physics notes place the hinges at x = -0.66 mm (Drosophila proportions). With our blade-element
wing the hover lift (about 1.45 mN) then acts behind the centre of mass and leaves a constant
nose-down pitch torque of about 0.96 uNm at the symmetric command, three times the whole pitch
authority of Eq. 11 (about 0.32 uNm per unit alpha, docs/plant.md): no command could hold the
insect level. A flying insect (and a balanced robot) carries its centre of mass under the mean
centre of lift, so the paper's trim (zero mean torque at (gamma, alpha_l, alpha_r) = 0, which Eq.
12 assumes by having no constant term) holds. This routine finds that hinge x, keeping y and z.

Pitch torque is affine in the hinge x: tau_y = z F_x - x F_z per wing (forces do not depend on the
hinge position), so two wingbeat-mean evaluations give the exact trim.

    python -m mfi_sim.trim            # report
    python -m mfi_sim.trim --write    # regenerate data/body_trim.json
    python -m mfi_sim.trim --write-hover   # regenerate data/hover_trim.json (6-DOF hover)

Free-flight hover (6-DOF, ``flight.dof = '6dof'``): the command (frequency, gamma, alpha_l,
alpha_r) at which the wingbeat-mean lift equals the weight and the mean torques vanish
(:func:`trim_hover`, stored in data/hover_trim.json, read by :func:`load_hover_trim`). The body
trim above stays as found at 150 Hz (the attitude mode's numbers do not move); the pitch torque
left at the lower hover frequency is trimmed by the command's alphas.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from mfi_common.command import KinematicCommand

from .params import BODY_TRIM_FILE, BodyParams, FlightParams, PlantConfig

#: Free-flight hover command, written by ``python -m mfi_sim.trim --write``.
HOVER_TRIM_FILE = BODY_TRIM_FILE.with_name('hover_trim.json')

#: Wingbeats flown from the steady thorax state before the mean torque is read: the thorax
#: settles to 5% in 1.4 wingbeats from rest (docs/plant.md), and from 'steady' it starts on orbit.
SETTLE_WINGBEATS = 3


def mean_hover_torque(config: PlantConfig) -> np.ndarray:
    """Wingbeat-mean body torque [N m] at the symmetric command, after the thorax has settled."""
    from .plant import Plant  # the plant imports params; keep this module importable from there

    plant = Plant(config)
    plant.reset(thorax='steady')
    cmd = KinematicCommand(frequency_hz=config.kinematics.nominal_frequency_hz)
    for _ in range(SETTLE_WINGBEATS):
        plant.reset(thorax='keep')  # attitude and rate back to rest, thorax on its orbit
        wb = plant.step_wingbeat(cmd, record=False)
    return np.asarray(wb.mean_torque_body_Nm)


def trim_hinge_x(config: PlantConfig | None = None) -> float:
    """The hinge x [m] (body frame, relative to the CoM) that zeroes the hover pitch torque."""
    config = config or PlantConfig()
    h = np.array(config.body.hinge_left_m, dtype=float)
    probe_m = 1e-4  # a 0.1 mm shift: well inside the affine range, far above round-off

    def pitch(x: float) -> float:
        body = replace(config.body, hinge_left_m=(x, h[1], h[2]))
        return float(mean_hover_torque(replace(config, body=body))[1])

    t0, t1 = pitch(h[0]), pitch(h[0] + probe_m)
    return float(h[0] - t0 * probe_m / (t1 - t0))


#: Fixed-point iterations for the hover rate offset: the map is affine up to the gyroscopic term
#: w x Jw (about 1e-4 of the flapping torque at the offset's rates), so two iterations converge
#: to round-off; three leave margin.
RATE_OFFSET_ITERATIONS = 3


def hover_rate_offset(config: PlantConfig | None = None,
                      cmd: KinematicCommand | None = None) -> np.ndarray:
    """Body rate [rad/s] at the start of a wingbeat, on the hover orbit, for zero mean rate.

    With the wings flapping (thorax on its orbit), the periodic flapping torque swings the body
    rate within every wingbeat (the paper's "highly oscillatory" pitch rate). Starting a wingbeat
    from rest puts the whole swing on one side: its wingbeat-mean rate is about 10 rad/s in pitch,
    and nothing damps it. A hovering insect's rate oscillates about zero mean instead; this is the
    start-of-wingbeat rate of that orbit (add the wanted mean rate to it). Found by simulation.
    """
    from .plant import Plant

    config = config or PlantConfig()
    if config.flight.dof == '6dof':
        return hover_orbit(config, cmd)[0]
    cmd = cmd or KinematicCommand(frequency_hz=config.kinematics.nominal_frequency_hz)
    offset = np.zeros(3)
    for _ in range(RATE_OFFSET_ITERATIONS):
        plant = Plant(config)
        plant.reset(omega0_rad_s=offset, thorax='steady')
        wb = plant.step_wingbeat(cmd, record=False)
        offset = offset - np.asarray(wb.mean_omega_rad_s)
    return offset


def hover_orbit(config: PlantConfig,
                cmd: KinematicCommand | None = None) -> tuple[np.ndarray, np.ndarray]:
    """6-DOF: (body rate [rad/s], CoM velocity [m/s, fixed frame]) at the start of a wingbeat on
    the hover orbit, for zero wingbeat-mean rate and velocity (add the wanted means to them).

    As :func:`hover_rate_offset`, and for the velocity too: the periodic aerodynamic force swings
    the velocity within every wingbeat, so a wingbeat started at rest has a mean velocity of
    about 2 cm/s forward at the hover trim. Found by simulation (the same fixed point).
    """
    from .plant import Plant

    cmd = cmd or KinematicCommand(frequency_hz=config.kinematics.nominal_frequency_hz)
    w_off, v_off = np.zeros(3), np.zeros(3)
    for _ in range(RATE_OFFSET_ITERATIONS):
        plant = Plant(config)
        plant.reset(omega0_rad_s=w_off, thorax='steady', velocity_m_s=v_off)
        wb = plant.step_wingbeat(cmd, record=False)
        w_off = w_off - np.asarray(wb.mean_omega_rad_s)
        v_off = v_off - np.asarray(wb.mean_velocity_m_s)
    return w_off, v_off


#: Wingbeats the thorax settles on a new frequency's orbit before a hover evaluation.
HOVER_SETTLE_WINGBEATS = 4
#: Newton iterations of the hover trim (two unknowns, nearly linear: converges in 3-4).
HOVER_NEWTON_ITERATIONS = 6
#: Finite-difference probes of the hover trim's Jacobian: frequency [Hz], alpha [-].
HOVER_PROBE_HZ, HOVER_PROBE_ALPHA = 0.5, 0.02
#: Frequency the trim starts from [Hz]: the physics notes' lift map puts hover near 124 Hz.
HOVER_START_HZ = 124.0


def hover_loads(config: PlantConfig, cmd: KinematicCommand) -> tuple[np.ndarray, np.ndarray]:
    """Wingbeat-mean force [N] and torque [N m] (body frame) of ``cmd`` in hover: 6-DOF plant,
    thorax settled on the command's orbit, body level and at rest on the mean (the start rate
    and velocity of :func:`hover_orbit`) at the start of the measured wingbeat."""
    from .plant import Plant

    config = replace(config, flight=replace(config.flight, dof='6dof'))
    w_off, v_off = hover_orbit(config, cmd)
    plant = Plant(config)
    plant.reset(thorax='steady')
    for _ in range(HOVER_SETTLE_WINGBEATS):
        plant.reset(omega0_rad_s=w_off, thorax='keep', velocity_m_s=v_off)
        wb = plant.step_wingbeat(cmd, record=False)
    return np.asarray(wb.mean_force_body_N), np.asarray(wb.mean_torque_body_Nm)


def trim_hover(config: PlantConfig | None = None) -> tuple[KinematicCommand, dict]:
    """The free-flight hover command and its residuals.

    Unknowns: the frequency f (mean lift = weight, lift linear in f: Fig. 6) and a symmetric
    alpha_l = alpha_r = a (mean pitch torque zero); gamma = 0 and the symmetric command make
    roll and yaw torques vanish by the left-right symmetry. Newton on (f, a) with
    finite-difference Jacobians. Returns the command and a dict of the figures (mean force and
    torque at the trim, the pitch torque at the trim frequency with a = 0).
    """
    config = config or PlantConfig()
    weight = config.body.mass_kg * config.flight.gravity_m_s2

    def residual(f: float, a: float) -> np.ndarray:
        F, T = hover_loads(config, KinematicCommand(alpha_l=a, alpha_r=a, frequency_hz=f))
        return np.array([F[2] - weight, T[1]])

    f, a = HOVER_START_HZ, 0.0
    for _ in range(HOVER_NEWTON_ITERATIONS):
        r = residual(f, a)
        jac = np.column_stack([(residual(f + HOVER_PROBE_HZ, a) - r) / HOVER_PROBE_HZ,
                               (residual(f, a + HOVER_PROBE_ALPHA) - r) / HOVER_PROBE_ALPHA])
        df, da = np.linalg.solve(jac, -r)
        f, a = f + df, a + da
    cmd = KinematicCommand(alpha_l=a, alpha_r=a, frequency_hz=f)
    F, T = hover_loads(config, cmd)
    _, T0 = hover_loads(config, KinematicCommand(frequency_hz=f))
    return cmd, {'mean_force_body_N': F.tolist(), 'mean_torque_body_Nm': T.tolist(),
                 'weight_N': weight, 'pitch_torque_untrimmed_Nm': float(T0[1]),
                 'lift_per_hz_N': float(jac[0, 0]), 'pitch_torque_per_alpha_Nm': float(jac[1, 1])}


def load_hover_trim(path: Path = HOVER_TRIM_FILE) -> KinematicCommand:
    """The shipped free-flight hover command (gamma, alpha_l, alpha_r, frequency_hz) of the
    default plant in 6-DOF (data/hover_trim.json)."""
    d = json.loads(Path(path).read_text())['command']
    return KinematicCommand(d['gamma'], d['alpha_l'], d['alpha_r'], d['frequency_hz'])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description='Hover trim of the hinge position.')
    ap.add_argument('--write', action='store_true', help=f'write {BODY_TRIM_FILE}')
    ap.add_argument('--write-hover', action='store_true', help='write data/hover_trim.json')
    args = ap.parse_args(argv)
    untrimmed = BodyParams(hinge_left_m=(-0.66e-3, 1.58e-3, 2.64e-3))
    base = replace(PlantConfig(), body=untrimmed)
    before = mean_hover_torque(base)
    x = trim_hinge_x(base)
    after = mean_hover_torque(replace(base, body=replace(untrimmed, hinge_left_m=(
        x, *untrimmed.hinge_left_m[1:]))))
    print(f'hinge x: notes -0.660 mm -> trimmed {x * 1e3:.6f} mm')
    print(f'hover torque before [uNm]: {np.round(before * 1e6, 4).tolist()}')
    print(f'hover torque after  [uNm]: {np.round(after * 1e6, 6).tolist()}')
    print(f'hover rate offset [rad/s] (start of a wingbeat, zero mean): '
          f'{np.round(hover_rate_offset(), 4).tolist()}')
    if args.write:
        Path(BODY_TRIM_FILE).write_text(json.dumps({
            'description': 'Wing hinge x relative to the CoM [m, body frame] that trims hover '
                           '(zero mean pitch torque at the symmetric Eq. 11 command).',
            'hinge_x_m': x,
            'provenance': {'command': 'python -m mfi_sim.trim --write',
                           'from_hinge_m': list(untrimmed.hinge_left_m),
                           'hover_torque_before_uNm': (before * 1e6).tolist(),
                           'hover_torque_after_uNm': (after * 1e6).tolist()},
        }, indent=2) + '\n')
        print(f'wrote {BODY_TRIM_FILE}')
    cmd, figures = trim_hover(PlantConfig(flight=FlightParams(dof='6dof')))
    print(f'free-flight hover (6dof): f = {cmd.frequency_hz:.4f} Hz, alpha_l = alpha_r = '
          f'{cmd.alpha_l:.5f}; pitch torque before the alpha trim '
          f'{figures["pitch_torque_untrimmed_Nm"] * 1e6:.4f} uNm; mean force [uN] '
          f'{np.round(np.array(figures["mean_force_body_N"]) * 1e6, 4).tolist()}, torque [uNm] '
          f'{np.round(np.array(figures["mean_torque_body_Nm"]) * 1e6, 6).tolist()}')
    if args.write_hover:
        Path(HOVER_TRIM_FILE).write_text(json.dumps({
            'description': 'Free-flight hover command of the default plant in 6-DOF: mean lift '
                           '= weight, mean torques zero (mfi_sim.trim.trim_hover).',
            'command': {'gamma': cmd.gamma, 'alpha_l': cmd.alpha_l, 'alpha_r': cmd.alpha_r,
                        'frequency_hz': cmd.frequency_hz},
            'provenance': {'command': 'python -m mfi_sim.trim --write-hover', **figures},
        }, indent=2) + '\n')
        print(f'wrote {HOVER_TRIM_FILE}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
