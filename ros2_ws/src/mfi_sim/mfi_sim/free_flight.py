"""What the 6-DOF plant shows in hover (docs/plant.md, "6-DOF"): the lift map and the thorax
range of the frequency input, the input jump a frequency change makes at a wingbeat boundary,
the rate damping of the flapping counter-torque and the translational drag.

    python -m mfi_sim.free_flight        # prints every figure (about a minute)

All from the default plant in 6-DOF at the hover trim (:func:`mfi_sim.trim.load_hover_trim`).
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np

from mfi_common.command import KinematicCommand

from .params import FlightParams, PlantConfig
from .plant import Plant
from .trim import HOVER_SETTLE_WINGBEATS, hover_loads, hover_orbit, load_hover_trim

#: Frequencies of the lift map and thorax range [Hz] (the physics notes' map spans 120-160).
FREQUENCIES_HZ = (100.0, 110.0, 120.0, 130.0, 140.0, 150.0, 155.0, 160.0)
#: Rate perturbation of the damping measurement [rad/s] and the wingbeats it is followed.
RATE_KICK_RAD_S = 5.0
DAMPING_WINGBEATS = 40
#: Body speeds of the drag measurement [m/s].
DRAG_SPEEDS_M_S = (0.1, 0.5)


def six_dof(config: PlantConfig | None = None) -> PlantConfig:
    config = config or PlantConfig()
    return replace(config, flight=replace(config.flight, dof='6dof'))


def lift_and_thorax(frequencies=FREQUENCIES_HZ) -> list[dict]:
    """Per frequency: the mean lift [N] of the symmetric command and the largest thorax input
    [uNm] over the 27 corner commands (gamma, alpha_l, alpha_r in {-1, 0, 1}), settled."""
    cfg = six_dof()
    rows = []
    for f in frequencies:
        F, _ = hover_loads(cfg, KinematicCommand(frequency_hz=f))
        peak = 0.0
        for c in itertools.product((-1.0, 0.0, 1.0), repeat=3):
            plant = Plant(cfg)
            plant.reset(thorax='steady')
            for _ in range(HOVER_SETTLE_WINGBEATS):
                wb = plant.step_wingbeat(KinematicCommand(*c, frequency_hz=f))
            peak = max(peak, float(np.max(np.abs(wb.thorax_input_uNm))))
        rows.append({'frequency_hz': f, 'lift_N': float(F[2]), 'peak_input_uNm': peak})
    return rows


def boundary_jump(df_hz: float) -> float:
    """Largest thorax input jump [uNm] between the last sample of a hover wingbeat and the first
    of the next, when the frequency steps by df_hz (0: the jump of one fine step, for scale)."""
    cmd = load_hover_trim()
    plant = Plant(six_dof())
    plant.reset(thorax='steady')
    for _ in range(HOVER_SETTLE_WINGBEATS):
        a = plant.step_wingbeat(cmd)
    b = plant.step_wingbeat(replace(cmd, frequency_hz=cmd.frequency_hz + df_hz))
    return float(np.max(np.abs(b.thorax_input_uNm[0] - a.thorax_input_uNm[-1])))


def rate_damping() -> dict[str, dict[str, float]]:
    """Flapping counter-torque damping about each body axis at hover.

    Per axis: c = -d(mean torque)/d(mean rate) [N m s] from one wingbeat started on the hover
    orbit with a RATE_KICK_RAD_S kick, and the rate time constant J_ii / c [s] it gives alone;
    and the free response's decay time [s] of the kicked wingbeat-mean rate over
    DAMPING_WINGBEATS (log-linear fit until it falls below 10%; negative: it grows), which
    includes the coupling with attitude and translation.
    """
    cfg = six_dof()
    cmd = load_hover_trim()
    offset, v_off = hover_orbit(cfg, cmd)
    J = np.array(cfg.body.inertia_kg_m2)
    base = Plant(cfg)
    base.reset(omega0_rad_s=offset, thorax='steady', velocity_m_s=v_off)
    b0 = base.step_wingbeat(cmd, record=False)
    out = {}
    for axis, name in enumerate(('roll', 'pitch', 'yaw')):
        kick = np.zeros(3)
        kick[axis] = RATE_KICK_RAD_S
        plant = Plant(cfg)
        plant.reset(omega0_rad_s=offset + kick, thorax='steady', velocity_m_s=v_off)
        t, w = [], []
        for k in range(DAMPING_WINGBEATS):
            wb = plant.step_wingbeat(cmd, record=False)
            if k == 0:
                c = -((wb.mean_torque_body_Nm[axis] - b0.mean_torque_body_Nm[axis])
                      / (wb.mean_omega_rad_s[axis] - b0.mean_omega_rad_s[axis]))
            t.append(plant.state.t_s)
            w.append(wb.mean_omega_rad_s[axis])
        t, w = np.array(t), np.array(w)
        keep = np.cumprod(np.abs(w) > 0.1 * RATE_KICK_RAD_S).astype(bool)
        slope = np.polyfit(t[keep], np.log(np.abs(w[keep])), 1)[0] if keep.sum() > 1 else -np.inf
        out[name] = {'damping_Nms': float(c), 'time_constant_s': float(J[axis, axis] / c),
                     'free_response_s': float(-1.0 / slope)}
    return out


def drag_coefficients() -> dict[str, list[float]]:
    """Mean force per body speed along each axis [N s/m] (-dF_i / v_i at hover, body level),
    and the mean pitch torque per forward speed [N m s/m], at each of DRAG_SPEEDS_M_S."""
    cfg = six_dof()
    cmd = load_hover_trim()
    offset, v_off = hover_orbit(cfg, cmd)

    def mean_loads(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        plant = Plant(cfg)
        plant.reset(thorax='steady')
        for _ in range(HOVER_SETTLE_WINGBEATS):
            plant.reset(omega0_rad_s=offset, thorax='keep', velocity_m_s=v_off + v)
            wb = plant.step_wingbeat(cmd, record=False)
        return wb.mean_force_body_N, wb.mean_torque_body_Nm

    F0, T0 = mean_loads(np.zeros(3))
    out: dict[str, list[float]] = {'x': [], 'y': [], 'z': [], 'pitch_torque_per_vx': []}
    for v in DRAG_SPEEDS_M_S:
        for axis, name in enumerate('xyz'):
            vel = np.zeros(3)
            vel[axis] = v
            F, T = mean_loads(vel)
            out[name].append(float(-(F[axis] - F0[axis]) / v))
            if axis == 0:
                out['pitch_torque_per_vx'].append(float((T[1] - T0[1]) / v))
    return out


#: Steps per wingbeat of the convergence table.
CONVERGENCE_STEPS = (100, 200, 400, 800)


def step_convergence(translational: bool) -> list[float]:
    """Largest change of the end state (position [mm], velocity [m/s], rate [100 rad/s], R)
    after two wingbeats of a moving, turning body in wind, per halving of the step from each
    CONVERGENCE_STEPS entry to the next (ratio 4 per halving: second order)."""
    from mfi_common.rotation import matrix_from_euler

    from .params import AeroParams, NumericsParams

    states = []
    for n in CONVERGENCE_STEPS:
        cfg = PlantConfig(aero=AeroParams(translational=translational),
                          numerics=NumericsParams(steps_per_wingbeat=n),
                          flight=FlightParams(dof='6dof', wind_m_s=(0.3, -0.2, 0.1)))
        plant = Plant(cfg)
        plant.reset(matrix_from_euler(0.3, -0.2, 0.5), [5.0, -8.0, 3.0], 'steady',
                    velocity_m_s=[0.5, 0.2, -0.3])
        for _ in range(2):
            plant.step_wingbeat(KinematicCommand(0.3, -0.5, 0.2, frequency_hz=140.0),
                                record=False)
        s = plant.state
        states.append(np.concatenate([s.position_m * 1e3, s.velocity_m_s,
                                      s.omega_rad_s * 1e-2, s.R.ravel()]))
    return [float(np.max(np.abs(a - b))) for a, b in itertools.pairwise(states)]


def main(argv: list[str] | None = None) -> int:
    del argv
    cfg = PlantConfig(flight=FlightParams(dof='6dof'))
    weight = cfg.body.mass_kg * cfg.flight.gravity_m_s2
    cmd = load_hover_trim()
    print(f'hover trim: f = {cmd.frequency_hz:.3f} Hz, alpha_l = alpha_r = {cmd.alpha_l:.4f}')
    for r in lift_and_thorax():
        print(f"f = {r['frequency_hz']:5.1f} Hz: mean lift {r['lift_N'] * 1e3:.4f} mN "
              f"({r['lift_N'] / weight:.3f} x weight), worst corner thorax input "
              f"{r['peak_input_uNm']:.2f} uNm")
    for df in (0.0, 1.0, 5.0, 10.0):
        print(f'thorax input jump at a boundary, frequency step {df:+.0f} Hz: '
              f'{boundary_jump(df):.4f} uNm')
    for axis, d in rate_damping().items():
        print(f"{axis:5s} rate damping {d['damping_Nms'] * 1e9:.2f} nN m s: time constant "
              f"J/c = {d['time_constant_s'] * 1e3:.1f} ms "
              f"({d['time_constant_s'] * cmd.frequency_hz:.1f} wingbeats); free response of the "
              f"kicked mean rate {d['free_response_s'] * 1e3:.1f} ms (negative: grows)")
    drag = drag_coefficients()
    m = cfg.body.mass_kg
    for name in 'xyz':
        c = drag[name]
        print(f'translational drag along body {name}: {c[0] * 1e6:.1f} uN s/m at '
              f'{DRAG_SPEEDS_M_S[0]} m/s, {c[1] * 1e6:.1f} at {DRAG_SPEEDS_M_S[1]} m/s '
              f'(m / c = {m / c[0] * 1e3:.0f} ms)')
    print('pitch torque per forward speed [uNm s/m]: '
          + ', '.join(f'{x * 1e6:.3f}' for x in drag['pitch_torque_per_vx']))
    for tr, what in ((False, 'rotational + added mass'), (True, 'full model')):
        d = step_convergence(tr)
        print(f'step halving ({what}), n = {CONVERGENCE_STEPS}: changes '
              + ', '.join(f'{x:.3g}' for x in d) + '; ratios '
              + ', '.join(f'{a / b:.2f}' for a, b in itertools.pairwise(d)))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
