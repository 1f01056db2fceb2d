"""Figures of the plant core reproducing the paper's Figs. 5, 6 and 7 (PNG, Agg backend).

Usage: ``python scripts/plant_figures.py OUTPUT_DIR [--samples 300]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)
import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np

from mfi_sim import maps, thorax
from mfi_sim.kinematics import corner_parameters, desired_motion, g_basis
from mfi_sim.params import PlantConfig
from mfi_sim.plant import KinematicCommand, Plant


def _fig5(out: Path, config: PlantConfig) -> list[Path]:
    plant = Plant(config)
    n_wb = 3
    res = {}
    for label, c in (('(1, 1, -1)', (1.0, 1.0, -1.0)), ('(0, 0, 0)', (0.0, 0.0, 0.0))):
        plant.reset(thorax='steady')
        wbs = [plant.step_wingbeat(KinematicCommand(*c)) for _ in range(n_wb)]
        res[label] = wbs[-1]
    fig, axs = plt.subplots(3, 1, figsize=(6, 7), sharex=True)
    for label, wb in res.items():
        ls = '-' if label == '(0, 0, 0)' else '--'
        ph = np.linspace(0.0, 1.0, wb.t_s.size + 1)[1:]
        for w, name in ((0, 'left'), (1, 'right')):
            axs[0].plot(ph, np.degrees(wb.wing_angle_rad[:, w, 0]), ls, label=f'{name} {label}')
            axs[1].plot(ph, np.degrees(wb.wing_angle_rad[:, w, 1]), ls, label=f'{name} {label}')
    th = np.linspace(0, 2 * np.pi, 200)
    axs[2].plot(th / (2 * np.pi), g_basis(th)[:, 2])
    axs[0].set_ylabel('stroke phi [deg]')
    axs[1].set_ylabel('rotation varphi [deg]')
    axs[2].set_ylabel('g(t)')
    axs[2].set_xlabel('t / T')
    axs[0].legend(fontsize=7)
    axs[0].set_title('Fig. 5a: simulated wing motion, (gamma, alpha_l, alpha_r)')
    p1 = out / 'fig5a_wing_motion.png'
    fig.tight_layout()
    fig.savefig(p1, dpi=110)
    plt.close(fig)

    thm = thorax.load_calibration()
    theta = np.linspace(0.0, 2 * np.pi, 400)
    fig, axs = plt.subplots(2, 2, figsize=(8, 6), sharex=True, sharey=True)
    for ga, al, ar in corner_parameters():
        q, qd, qdd = desired_motion(theta, thorax.W_PAPER_RAD_MS, ga, al, ar)
        u = thorax.feedforward_inputs(thm, q, qd, qdd)
        for w in range(2):
            for a in range(2):
                axs[a, w].plot(theta / (2 * np.pi), u[:, w, a], lw=0.8)
    for w, name in enumerate(('left', 'right')):
        for a in range(2):
            ax = axs[a, w]
            ax.axhline(10.0, color='k', ls=':')
            ax.axhline(-10.0, color='k', ls=':')
            ax.set_title(f'{name} wing, u{a + 1}')
            ax.set_ylabel('uNm')
    for ax in axs[1]:
        ax.set_xlabel('t / T')
    fig.suptitle('Fig. 5b: thorax inputs, all corners of {-1, 1}^3, limits +-10 uNm')
    p2 = out / 'fig5b_thorax_inputs.png'
    fig.tight_layout()
    fig.savefig(p2, dpi=110)
    plt.close(fig)
    return [p1, p2]


def run(
    output_dir: str | Path, n_samples: int = 300, config: PlantConfig | None = None
) -> list[Path]:
    """Write the PNGs into ``output_dir``; returns their paths."""
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    config = config or PlantConfig()
    paths = _fig5(out, config)
    rng = np.random.default_rng(0)
    tm = maps.torque_map(n_samples, rng, config)
    lm = maps.lift_map(n_samples, rng, config)
    fig, axs = plt.subplots(1, 2, figsize=(9, 4))
    g = np.linspace(-1, 1, 3)
    axs[0].plot(tm.params[:, 0], 1e6 * tm.torque_Nm[:, 0], '.', ms=3)
    axs[0].plot(g, 1e6 * (tm.roll_on_gamma.intercept + tm.roll_on_gamma.coef[0] * g), 'k-')
    axs[0].set_xlabel('gamma')
    axs[0].set_ylabel('mean tau_roll [uNm]')
    axs[0].set_title(f'R2 (gamma only) {tm.roll_on_gamma.r2:.3f}')
    f = np.linspace(*maps.LIFT_FREQUENCY_RANGE_HZ, 3)
    axs[1].plot(lm.frequency_hz, 1e3 * lm.lift_N, '.', ms=3)
    axs[1].plot(f, 1e3 * (lm.fit.intercept + lm.fit.coef[0] * f), 'k-')
    axs[1].axhline(1e3 * lm.weight_N, color='r', ls=':', label='weight 100 mg')
    axs[1].set_xlabel('wingbeat frequency [Hz]')
    axs[1].set_ylabel('mean lift f_z [mN]')
    axs[1].set_title(f'R2 {lm.fit.r2:.3f}')
    axs[1].legend()
    fig.suptitle('Fig. 6: roll torque vs gamma, lift vs frequency (random parameters)')
    fig.tight_layout()
    p = out / 'fig6_roll_lift.png'
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    fig = plt.figure(figsize=(10, 4.5))
    for i, (ax_name, fit) in enumerate((('pitch', tm.pitch_on_alphas), ('yaw', tm.yaw_on_alphas))):
        ax = fig.add_subplot(1, 2, i + 1, projection='3d')
        ax.scatter(tm.params[:, 1], tm.params[:, 2], 1e6 * tm.torque_Nm[:, i + 1], s=3)
        A, B = np.meshgrid(g, g)
        ax.plot_wireframe(
            A, B, 1e6 * (fit.intercept + fit.coef[0] * A + fit.coef[1] * B), color='k', lw=0.6
        )
        ax.set_xlabel('alpha_l')
        ax.set_ylabel('alpha_r')
        ax.set_zlabel(f'mean tau_{ax_name} [uNm]')
        ax.set_title(f'{ax_name}: R2 {fit.r2:.3f}')
    fig.suptitle('Fig. 7: pitch and yaw torques vs alpha_l, alpha_r')
    p = out / 'fig7_pitch_yaw.png'
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument('output_dir')
    ap.add_argument('--samples', type=int, default=300)
    a = ap.parse_args(argv)
    for p in run(a.output_dir, a.samples):
        print(p)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
